<launch>
  <!-- The Kinect's calibration: where camera_link is in base (Baxter's pedestal frame), as a
       static transform. iropro.launch sim:=false includes this file (calibration:=FILE for
       another). Write it with `rosrun iropro calibrate_camera` (docs/REAL_ROBOT.md), or by
       hand: x y z (m) and the rotation as a quaternion qx qy qz qw. These values are the work
       cell's torso-mounted Kinect (config/workcell.yaml, camera), measured on the thesis's
       robot: recalibrate for yours. -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="camera_calibration"
        args="0.189 0.04 0.775 -0.00337 0.42415 -0.00337 0.90558 base camera_link"/>
</launch>
