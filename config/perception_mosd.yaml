# Tabletop segmentation settings for the recorded clouds of shared/data/clouds (mOSD and the PCL
# test scenes): a Kinect-class camera 0.5-1.3 m from a table, mount unknown (segment_pcd levels
# the cloud on the table: z up, origin on the table below the camera, x the view direction).
# Loaded by `segment_pcd --params-file` and by launch/perception.launch (params:=mosd).
crop_x_min: 0.0
crop_x_max: 3.0
crop_y_min: -2.0
crop_y_max: 2.0
crop_z_min: -0.3
crop_z_max: 1.5
object_max_height: 0.6
cluster_min_points: 1000     # mOSD objects have 1800+ points; smaller groups are pieces of them
cluster_max_points: 150000
color_threshold: 0.0          # printed boxes: colour edges are everywhere, not between objects
plane_inlier_distance: 0.015 # Kinect at ~1 m: a tighter band keeps flat books and DVDs off the table
support_grow_hidden: false  # unknown objects: a thin box under a wide one may really be thin
object_models: ""             # not the work cell's blocks: every cluster is an unknown box
