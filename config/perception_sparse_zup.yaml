# Tabletop segmentation settings for a z-up cloud thinned to about 1 cm spacing, such as
# ROS-Industrial's training table.pcd (table near z = 0, objects up to ~30 cm tall): no crop
# worth having, a neighbour distance of two point spacings, and objects of a few dozen points.
crop_x_min: -5.0
crop_x_max: 5.0
crop_y_min: -5.0
crop_y_max: 5.0
crop_z_min: -2.0
crop_z_max: 3.0
table_min_points: 2000
plane_sample_stride: 2
object_max_height: 0.6
cluster_tolerance: 0.02
cluster_min_points: 30
cluster_max_points: 50000
object_models: ""             # not the work cell blocks
