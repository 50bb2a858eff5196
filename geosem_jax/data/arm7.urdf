<?xml version="1.0"?>
<!-- geosem_jax example robot: a 7-dof arm with inertials on its links. -->
<robot name="arm7">
  <link name="base_link">
    <inertial>
      <mass value="5" />
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1" />
    </inertial>
  </link>
  <link name="arm_link1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.05513713804903872 -0.05495856200188163 -0.039966743017754915" rpy="2.3471055195601043 -3.1085097693055483 2.0183376786311342" />
      <mass value="3.609412443684387" />
      <inertia ixx="0.031871680774298" ixy="0.001958257197249887" ixz="-0.00666656791583634" iyy="0.028626528644814447" iyz="0.0022708074246334366" izz="0.03491503078364543" />
    </inertial>
  </link>
  <joint name="arm_joint1" type="revolute">
    <parent link="base_link" />
    <child link="arm_link1" />
    <origin xyz="0 0 0.1" rpy="0 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="arm_link2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.02250792085460615 -0.09121159840772333 -0.09286394424528077" rpy="0.09354921677031136 -0.21233380514734268 2.621142423154155" />
      <mass value="0.8088057286598094" />
      <inertia ixx="0.027282687019582315" ixy="-0.0014869161084155764" ixz="-0.0008742316471985205" iyy="0.03170559238023978" iyz="-0.00020672814871761888" izz="0.031978581950532686" />
    </inertial>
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
    <inertial>
      <origin xyz="0.06943004927317387 0.027943433388505245 0.04835418947237141" rpy="-2.5667088121861585 0.25851425395397554 0.04883440092628666" />
      <mass value="2.137205077500008" />
      <inertia ixx="0.041151270562280615" ixy="-0.005560003603081806" ixz="-0.006377470958525837" iyy="0.04041474166083156" iyz="-0.01095802044595401" izz="0.029261316600572518" />
    </inertial>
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
    <inertial>
      <origin xyz="-0.06984239616632626 -0.011937306562362499 -0.052087207634095335" rpy="-0.6126212607780666 -2.5339829114537347 2.9394503366364164" />
      <mass value="2.7705109264885954" />
      <inertia ixx="0.018913028794466397" ixy="0.009527449461254556" ixz="-0.003146022952063089" iyy="0.02744538113830371" iyz="8.114537159110513e-05" izz="0.02960347091607675" />
    </inertial>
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
    <inertial>
      <origin xyz="-0.06388950031021767 0.07681137883929398 0.02831434104449615" rpy="0.4379020413683712 -0.7773064503478793 -0.5594844628322737" />
      <mass value="2.2988406531356023" />
      <inertia ixx="0.011832801998864505" ixy="-0.002089002314124261" ixz="0.0031730242592724433" iyy="0.014435667160688689" iyz="0.0040421307616242" izz="0.007441013606439225" />
    </inertial>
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
    <inertial>
      <origin xyz="0.004748021582096057 0.07456184171295488 -0.031157866600794767" rpy="0.5673149732935472 1.1541229557255104 -0.9084620318264607" />
      <mass value="1.827236936280029" />
      <inertia ixx="0.049892654966399066" ixy="-0.006495527756506157" ixz="0.013655883301214467" iyy="0.041469742694861395" iyz="-0.0033376336834922277" izz="0.03505469661925273" />
    </inertial>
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
    <inertial>
      <origin xyz="0.0026007165644416907 0.04516988411021744 -0.054715303460571185" rpy="-1.8942474933578068 -0.8599987332508956 -2.0143513371604422" />
      <mass value="3.2134899007725295" />
      <inertia ixx="0.03979814736552555" ixy="-0.012491857695148283" ixz="0.003287318938552684" iyy="0.027421621173997962" iyz="0.004653955935991112" izz="0.04918334010788825" />
    </inertial>
  </link>
  <joint name="arm_joint7" type="continuous">
    <parent link="arm_link6" />
    <child link="arm_link7" />
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit effort="50" velocity="2" />
  </joint>
  <link name="arm_flange">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.07563757188365611 -0.017670770018622314 0.08455191523369351" rpy="-2.709841362760041 -0.43984268875907606 0.12261522952881965" />
      <mass value="1.8212681145777816" />
      <inertia ixx="0.036077837891208886" ixy="-0.016167118629547336" ixz="0.012202844986978597" iyy="0.04318350080965257" iyz="0.008621007240198587" izz="0.03869454174884733" />
    </inertial>
  </link>
  <joint name="arm_flange_joint" type="fixed">
    <parent link="arm_link7" />
    <child link="arm_flange" />
    <origin xyz="0 0 0.107" rpy="0.0 0.0 0.0" />
  </joint>
  <gazebo reference="base_link">
    <sensor type="imu" name="imu" />
  </gazebo>
</robot>
