<launch>
  <!-- Tabletop perception: segments the Kinect's registered cloud into the table and the objects
       on it, as landmarks in `base`. Call /tabletop_segmentation/segment (iropro/Segment); the
       latest result is latched on ~result, rviz boxes and labels on ~markers.
       Defaults are the work cell's (config/workcell.yaml, perception); params:=mosd loads the
       settings for the recorded mOSD / PCL clouds (config/perception_mosd.yaml) on top. -->
  <arg name="cloud" default="camera/depth_registered/points"/>  <!-- the Kinect driver's registered cloud -->
  <arg name="params" default="workcell"/>            <!-- workcell | mosd -->
  <arg name="continuous" default="false"/>           <!-- also segment incoming clouds unasked -->
  <arg name="output" default="screen"/>

  <node pkg="iropro" type="tabletop_segmentation" name="tabletop_segmentation" output="$(arg output)"
        respawn="true" respawn_delay="1">
    <remap from="~cloud" to="$(arg cloud)"/>
    <!-- the node -->
    <param name="target_frame" value="base"/>                 <!-- landmarks are in base (REP 105) -->
    <param name="tf_timeout" value="0.5"/>                    <!-- wait this long for the cloud's transform, s -->
    <param name="wait_timeout" value="3.0"/>                  <!-- ~segment's wait for a cloud when the request says 0, s -->
    <param name="fresh_cloud" value="true"/>                  <!-- ~segment uses a cloud that arrives after the call -->
    <param name="continuous" value="$(arg continuous)"/>
    <param name="continuous_period" value="0.5"/>             <!-- at most one unasked segmentation per period, s -->
    <!-- the pipeline -->
    <param name="crop_x_min" value="0.0"/>                    <!-- crop box in base, metres -->
    <param name="crop_x_max" value="1.0"/>                    <!-- crop box in base, metres -->
    <param name="crop_y_min" value="-0.65"/>                  <!-- crop box in base, metres -->
    <param name="crop_y_max" value="0.6"/>                    <!-- crop box in base, metres -->
    <param name="crop_z_min" value="-0.5"/>                   <!-- crop box in base, metres -->
    <param name="crop_z_max" value="2.0"/>                    <!-- crop box in base, metres -->
    <param name="plane_max_angle_deg" value="10.0"/>          <!-- largest tilt of the table plane -->
    <param name="table_min_points" value="5000"/>             <!-- fewest points a table needs -->
    <param name="plane_inlier_distance" value="0.03"/>        <!-- RANSAC inlier band, metres -->
    <param name="plane_refine_distance" value="0.01"/>        <!-- least-squares refit band, metres -->
    <param name="plane_sample_stride" value="4"/>             <!-- RANSAC sees every n-th row/column -->
    <param name="plane_max_iterations" value="200"/>          <!-- RANSAC iterations at most -->
    <param name="object_min_height" value="0.025"/>           <!-- object points start this far above the table -->
    <param name="object_max_height" value="0.5"/>             <!-- and end this far above it -->
    <param name="hull_margin" value="0.0"/>                   <!-- points this far outside the table outline still count -->
    <param name="clustering" value="auto"/>                   <!-- convex | euclidean | auto -->
    <param name="cluster_tolerance" value="0.01"/>            <!-- largest gap inside one object, metres -->
    <param name="cluster_tolerance_per_metre" value="0.005"/> <!-- gap allowance added per metre of range (organized clouds) -->
    <param name="cluster_min_points" value="100"/>            <!-- smaller clusters are noise -->
    <param name="cluster_max_points" value="8000"/>           <!-- larger clusters are not objects -->
    <param name="patch_block_pixels" value="8"/>              <!-- patch tile size, organized clouds -->
    <param name="patch_cell_size" value="0.02"/>              <!-- patch cell size, unorganized clouds, metres -->
    <param name="concavity_tolerance_deg" value="25.0"/>      <!-- concave connections flatter than this still join -->
    <param name="smoothness_check" value="false"/>            <!-- split patches offset along their normals -->
    <param name="smoothness_threshold" value="0.1"/>          <!-- slack of the smoothness check -->
    <param name="sanity_check" value="false"/>                <!-- LCCP's sanity criterion -->
    <param name="k_factor" value="0"/>                        <!-- LCCP's extended convexity (use_pcl_lccp only) -->
    <param name="use_pcl_lccp" value="false"/>                <!-- group with PCL's LCCPSegmentation (slower) -->
    <param name="color_threshold" value="0.15"/>              <!-- chromaticity step that separates patches (0 = off) -->
    <param name="min_segment_patches" value="2"/>             <!-- smaller segments join a neighbour -->
    <param name="stack_split" value="true"/>                  <!-- split groups at horizontal surfaces things stand on -->
    <param name="stack_step_height" value="0.02"/>            <!-- rise above a surface that counts as standing on it -->
    <param name="stack_margin" value="0.015"/>                <!-- outline margin when assigning patches to surfaces -->
    <param name="stack_min_level_points" value="100"/>        <!-- points of a horizontal surface -->
    <param name="occlusion_merge" value="true"/>              <!-- join coplanar pieces with an occluder between -->
    <param name="occlusion_max_angle_deg" value="10.0"/>      <!-- largest angle between the pieces -->
    <param name="occlusion_max_distance" value="0.015"/>      <!-- largest offset between their planes -->
    <param name="occlusion_min_face_points" value="100"/>     <!-- points of a piece's face -->
    <param name="container_merge" value="true"/>              <!-- concave insides join the outside at their rim -->
    <param name="container_min_concavity" value="0.04"/>      <!-- mean concavity of an inside -->
    <param name="absorb_fragments" value="true"/>             <!-- small groups join the group they touch most -->
    <param name="crease_refinement" value="true"/>            <!-- seam points go to the nearest face plane -->
    <param name="reference_width" value="640"/>               <!-- counts are for organized frames this wide (0: as given) -->
    <param name="box_trim_fraction" value="0.0"/>             <!-- points ignored at each end of an extent -->
    <param name="table_snap_height" value="0.035"/>           <!-- lower bottoms stand on the table, metres -->
    <param name="support_min_overlap" value="0.2"/>           <!-- footprint overlap to rest on an object -->
    <param name="support_contact_tolerance" value="0.02"/>    <!-- gap between a top and the bottom resting on it, metres -->
    <param name="support_grow_hidden" value="true"/>          <!-- a supporter seen as a sliver reaches under what it carries -->
    <!-- the work cell's object types (config/workcell.yaml object_types), read from their piles -->
    <param name="object_models" value="cube 0.066 0.066 0.05 box; base 0.04 0.11 0.04 box; roof 0.04 0.067 0.05 gable"/>
    <param name="model_height_tolerance" value="0.008"/>      <!-- a stack's heights against its pile's, metres -->
    <param name="model_footprint_tolerance" value="0.012"/>   <!-- faces seen against a type's sides, metres -->
    <param name="model_connect_distance" value="0.004"/>      <!-- neighbouring pixels farther apart (plus the pixel term) are not one surface -->
    <param name="model_connect_pixels" value="3.0"/>          <!-- pixel spacings added to model_connect_distance -->
    <rosparam if="$(eval params == 'mosd')" command="load" file="$(find iropro)/config/perception_mosd.yaml"/>
  </node>
</launch>
