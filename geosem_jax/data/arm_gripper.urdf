<?xml version="1.0"?>
<!-- geosem_jax example robot: a 7-dof arm with a two-finger gripper (the second finger mimics the first). -->
<robot name="arm_gripper">
  <link name="world_link">
    <inertial>
      <mass value="5" />
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1" />
    </inertial>
  </link>
  <link name="link0">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="world_joint" type="fixed">
    <parent link="world_link" />
    <child link="link0" />
    <origin xyz="0.1 0.2 0.0" rpy="0 0 0.3" />
  </joint>
  <link name="arm_link1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint1" type="revolute">
    <parent link="link0" />
    <child link="arm_link1" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="arm_link2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1" />
    <child link="arm_link2" />
    <origin xyz="0 0 0.333" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-1.76" upper="1.76" effort="50" velocity="2" />
  </joint>
  <link name="arm_link3">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2" />
    <child link="arm_link3" />
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="arm_link4">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3" />
    <child link="arm_link4" />
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.07" upper="-0.07" effort="50" velocity="2" />
  </joint>
  <link name="arm_link5">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4" />
    <child link="arm_link5" />
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="arm_link6">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint6" type="revolute">
    <parent link="arm_link5" />
    <child link="arm_link6" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.02" upper="3.75" effort="50" velocity="2" />
  </joint>
  <link name="arm_link7">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_joint7" type="revolute">
    <parent link="arm_link6" />
    <child link="arm_link7" />
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="arm_flange">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="arm_flange_joint" type="fixed">
    <parent link="arm_link7" />
    <child link="arm_flange" />
    <origin xyz="0 0 0.107" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="hand">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="hand_joint" type="fixed">
    <parent link="arm_flange" />
    <child link="hand" />
    <origin xyz="0 0 0.107" rpy="0 0 -0.7853981633974483" />
  </joint>
  <link name="finger1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand" />
    <child link="finger1" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
  </joint>
  <link name="finger2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand" />
    <child link="finger2" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 -1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
    <mimic joint="finger_joint1" multiplier="1.0" offset="0.0" />
  </joint>
  <link name="knuckle">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="knuckle_joint" type="revolute">
    <parent link="hand" />
    <child link="knuckle" />
    <origin xyz="0.0 0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.8" upper="0.8" effort="50" velocity="2" />
    <mimic joint="finger_joint1" multiplier="-12.5" offset="0.1" />
  </joint>
  <link name="tcp">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="tcp_joint" type="fixed">
    <parent link="knuckle" />
    <child link="tcp" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <gazebo reference="world_link">
    <sensor type="imu" name="imu" />
  </gazebo>
</robot>
