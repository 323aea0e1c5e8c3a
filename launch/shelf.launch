<launch>
  <!-- Shelf-arrangement goals (thesis chapter 6): the top four arrangements for the objects on the
       shelf board, as rviz markers and iropro/ShelfProposals; ~specify, ~select, ~confirm.
       Every section of config/shelf.yaml becomes a ~param of the node (board pose and size,
       clearance, tolerances, priors); override one after the rosparam line, e.g.
       <rosparam param="board/clearance">0.04</rosparam> -->
  <arg name="config" default="$(find iropro)/config/shelf.yaml"/>
  <arg name="world_state_topic" default="iropro_core/world_state"/>
  <node pkg="iropro" type="shelf_node" name="shelf" output="screen" respawn="true"
        respawn_delay="1">
    <param name="config_file" value="$(arg config)"/>
    <param name="world_state_topic" value="$(arg world_state_topic)"/>
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
