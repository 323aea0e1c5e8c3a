<launch>
  <!-- The main job, headless: the whole stack (simulator, perception, planner, teaching core,
       workcell) and run_scenario, which teaches and solves the thesis's tasks through the core's
       services exactly as a person would (docs/SCENARIOS.md). `make demo` runs this.
         roslaunch iropro demo.launch                       every scenario in scenarios/, in order
         roslaunch iropro demo.launch scenario:=FILE        one scenario (and what it requires)
         roslaunch iropro demo.launch run:=false            only the stack (drive it yourself) -->
  <arg name="scenario" default="$(find iropro)/scenarios"/>  <!-- a file or a folder -->
  <arg name="report" default=""/>            <!-- report folder; empty: reports/<timestamp> -->
  <arg name="run" default="true"/>           <!-- false: start the stack only -->
  <arg name="realtime" default="false"/>     <!-- false: the simulator runs as fast as it can -->
  <arg name="camera_rate" default="10.0"/>   <!-- Hz of simulated time -->
  <arg name="camera_width" default="320"/>   <!-- 320x240 or 640x480 -->
  <arg name="camera_height" default="240"/>
  <arg name="db_path" default=""/>           <!-- the core's database; empty: $ROS_HOME/iropro.db -->
  <arg name="recordings_dir" default=""/>    <!-- demonstrations saved as .csv + .bag; empty: $ROS_HOME/iropro_recordings -->

  <include file="$(find iropro)/launch/sim.launch">
    <arg name="gui" value="false"/>
    <arg name="realtime" value="$(arg realtime)"/>
    <arg name="camera_rate" value="$(arg camera_rate)"/>
    <arg name="camera_width" value="$(arg camera_width)"/>
    <arg name="camera_height" value="$(arg camera_height)"/>
  </include>
  <include file="$(find iropro)/launch/perception.launch">
    <arg name="output" value="log"/>
  </include>
  <include file="$(find iropro)/launch/planner.launch"/>
  <include file="$(find iropro)/launch/core.launch">
    <arg name="db_path" value="$(arg db_path)"/>
    <arg name="recordings_dir" value="$(arg recordings_dir)"/>
  </include>
  <node pkg="iropro" type="workcell_node" name="workcell" respawn="true"/>

  <node if="$(arg run)" pkg="iropro" type="run_scenario" name="run_scenario" output="screen"
        required="true" args="$(arg scenario) --report '$(arg report)'"/>
</launch>
