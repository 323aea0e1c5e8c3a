<launch>
  <!-- The rviz teaching interface (docs/GUI.md): an interactive-marker server on /iropro_gui
       (rviz: InteractiveMarkers display, update topic /iropro_gui/update) and text panels on
       /iropro_gui/panels (MarkerArray). It drives only iropro_core's services and action.
       Dragging a gripper marker: drag:=hand (simulation) pushes the zero-g arm with the
       simulated person's hand (sim/teach_target/<arm>); drag:=robot (a real robot, or the
       simulator driven as one) sends the pose to the core, which moves the arm there (IK and
       the arm's trajectory action: iropro_core/gripper_target/<arm>). -->
  <arg name="user" default=""/>                   <!-- shown in the status panel (empty: $USER) -->
  <arg name="check_perception" default="true"/>   <!-- execution compares the scene after each step -->
  <arg name="on_failure" default="ask"/>          <!-- a failed step: ask (retry / continue / re-plan / stop), replan, stop -->
  <arg name="workcell_file" default=""/>          <!-- empty: config/workcell.yaml -->
  <arg name="drag" default="hand"/>               <!-- hand (simulator) | robot -->
  <node pkg="iropro" type="gui_node" name="gui" output="screen" respawn="true" respawn_delay="2">
    <param name="server_name" value="iropro_gui"/>          <!-- topics /iropro_gui/update, /feedback, /panels -->
    <param name="core_namespace" value="iropro_core"/>
    <param name="shelf_namespace" value="shelf"/>
    <param name="drag" value="$(arg drag)"/>
    <param name="teach_topic_prefix" value="sim/teach_target"/>   <!-- drag:=hand: + /left, /right -->
    <param name="target_topic_prefix" value="iropro_core/gripper_target"/>   <!-- drag:=robot -->
    <param name="frame" value="base"/>
    <param name="workcell_file" value="$(arg workcell_file)"/>
    <param name="user" value="$(arg user)"/>
    <param name="check_perception" value="$(arg check_perception)"/>
    <param name="on_failure" value="$(arg on_failure)"/>
    <rosparam param="menu_position">[0.6, -1.55, 0.25]</rosparam>   <!-- the menu button, in base -->
    <param name="text_height" value="0.052"/>     <!-- panel text, metres -->
    <!-- the top of each panel column in base: status (top), action side (left), problem and plan (right) -->
    <rosparam param="panel_columns">{top: [0.0, 0.0, 1.5], left: [-0.1, -1.6, 1.2], right: [-0.1, 1.6, 1.2]}</rosparam>
    <param name="pose_rate" value="5.0"/>         <!-- Hz: gripper markers follow the real grippers -->
    <param name="reach_timeout" value="3.0"/>     <!-- s without progress before "cannot reach there" -->
    <param name="reach_tolerance" value="0.02"/>  <!-- m: a dragged gripper counts as arrived -->
    <param name="service_wait" value="2.0"/>      <!-- s a core service may be missing before "not running" -->
  </node>
</launch>
