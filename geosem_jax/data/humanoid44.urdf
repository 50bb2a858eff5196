<?xml version="1.0"?>
<!-- geosem_jax example robot: a 44-dof humanoid (legs, torso, arms, three-finger hands) with inertials. -->
<robot name="humanoid44">
  <link name="pelvis">
    <inertial>
      <mass value="5" />
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1" />
    </inertial>
  </link>
  <link name="waist">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.018845854435773773 0.09383678962888439 -0.06753657504288664" rpy="2.2449423600401266 -2.1171490019909616 -1.018115101461364" />
      <mass value="1.1808296841365373" />
      <inertia ixx="0.034905181902867836" ixy="-0.003349734882293078" ixz="0.008754101158001787" iyy="0.03931880484957495" iyz="-0.010246627174559892" izz="0.05518172932975321" />
    </inertial>
  </link>
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis" />
    <child link="waist" />
    <origin xyz="0 0 0.1" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2" />
  </joint>
  <link name="torso">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.08255178133710668 0.009241285812681174 -0.059315223340355154" rpy="-1.248592461137577 2.998049996190998 -1.4035058045084625" />
      <mass value="3.4125015286769713" />
      <inertia ixx="0.02829539615576925" ixy="-0.0020976667382541186" ixz="0.005382406468166423" iyy="0.037917910364118707" iyz="-0.00042612427353451926" izz="0.03159270395891592" />
    </inertial>
  </link>
  <joint name="waist_pitch" type="revolute">
    <parent link="waist" />
    <child link="torso" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.5" upper="1.2" effort="50" velocity="2" />
  </joint>
  <link name="neck">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.058148211408400735 0.08106735055583733 -0.05883085256103689" rpy="3.003036615883423 2.476818416118702 0.4154830616715084" />
      <mass value="1.4645899773144893" />
      <inertia ixx="0.036307135541095714" ixy="-0.003541132460906244" ixz="-0.003215237316781834" iyy="0.03806267181186255" iyz="-0.010546772170315024" izz="0.021358924037931288" />
    </inertial>
  </link>
  <joint name="neck_yaw" type="revolute">
    <parent link="torso" />
    <child link="neck" />
    <origin xyz="0 0 0.45" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2" />
  </joint>
  <link name="head">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.01250316497595702 0.03869345917574532 0.09907713724208264" rpy="-1.6731257711711438 1.6237396822808998 -0.1458492179252402" />
      <mass value="2.968010435893968" />
      <inertia ixx="0.023240900507368423" ixy="0.0010368348728828356" ixz="-0.0031642353300599386" iyy="0.019858237935341166" iyz="-0.0073795542825761526" izz="0.02396435678607587" />
    </inertial>
  </link>
  <joint name="neck_pitch" type="revolute">
    <parent link="neck" />
    <child link="head" />
    <origin xyz="0 0 0.08" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.040226309389753856 0.009398822374889454 0.09235855979642166" rpy="-1.697796463057044 -2.6526997376544044 2.091612583733127" />
      <mass value="0.39855346017987064" />
      <inertia ixx="0.025179944636213245" ixy="-0.0004738967101880007" ixz="0.002869930857700677" iyy="0.022640684902241828" iyz="0.0010235301389252486" izz="0.03328520898771513" />
    </inertial>
  </link>
  <joint name="left_arm_joint1" type="revolute">
    <parent link="torso" />
    <child link="left_arm_link1" />
    <origin xyz="0 0.22 0.35" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.05075513036579135 0.06918963434670972 -0.06897540070745821" rpy="1.2823562329124307 -1.0939490555446278 -1.9885428234243336" />
      <mass value="1.2017691358964222" />
      <inertia ixx="0.006608294614089065" ixy="8.154357064638316e-05" ixz="0.00017916846682414206" iyy="0.006681375876195143" iyz="-0.00012302608184696823" izz="0.006474761845693292" />
    </inertial>
  </link>
  <joint name="left_arm_joint2" type="revolute">
    <parent link="left_arm_link1" />
    <child link="left_arm_link2" />
    <origin xyz="0 0 0.333" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-1.76" upper="1.76" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link3">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.06004610049315351 -0.08313172061598822 -0.05555039841832324" rpy="2.8769811106051764 2.5568124632543503 2.031765329394177" />
      <mass value="0.6554649762706121" />
      <inertia ixx="0.04107796466468806" ixy="-0.0019123982547424264" ixz="-0.005600079239538512" iyy="0.044610888502401455" iyz="-0.005830440722888861" izz="0.022703555211357945" />
    </inertial>
  </link>
  <joint name="left_arm_joint3" type="revolute">
    <parent link="left_arm_link2" />
    <child link="left_arm_link3" />
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link4">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.08748084829347122 -0.04787783737303102 0.07187069647960667" rpy="-2.12307814566081 0.6314310149101052 0.75633936337405" />
      <mass value="1.5072689523153224" />
      <inertia ixx="0.027459246552227413" ixy="-0.009875056606464603" ixz="-0.007419239936461036" iyy="0.029110461553666506" iyz="0.003936884006094237" izz="0.03986522820564988" />
    </inertial>
  </link>
  <joint name="left_arm_joint4" type="revolute">
    <parent link="left_arm_link3" />
    <child link="left_arm_link4" />
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.07" upper="-0.07" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link5">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.06426366788345927 -0.008948008480146291 0.06251456100415587" rpy="-2.854921704974258 1.2379468368935633 -3.033320769946566" />
      <mass value="0.22199389730564184" />
      <inertia ixx="0.028399710882935823" ixy="-0.00918284044833512" ixz="-0.003913662361806708" iyy="0.024921196587535596" iyz="-0.0021539077699700856" izz="0.026156170757030944" />
    </inertial>
  </link>
  <joint name="left_arm_joint5" type="revolute">
    <parent link="left_arm_link4" />
    <child link="left_arm_link5" />
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link6">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.03825987010356152 0.07863501982214921 -0.06661218360547852" rpy="-0.3061584003931537 0.8240027601066977 2.1363049968093817" />
      <mass value="1.110831318813025" />
      <inertia ixx="0.03255142520086809" ixy="-0.004263904681958006" ixz="-0.008419446205999815" iyy="0.030827005024269147" iyz="0.0042225258995063275" izz="0.033282453533798814" />
    </inertial>
  </link>
  <joint name="left_arm_joint6" type="revolute">
    <parent link="left_arm_link5" />
    <child link="left_arm_link6" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.02" upper="3.75" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_link7">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.08335186913989798 0.07380489250461983 0.012504486534605758" rpy="-0.9960632389486048 -1.3081318034022387 -2.3186783410796257" />
      <mass value="0.9297158627656277" />
      <inertia ixx="0.03657158992714408" ixy="0.0015096280248305149" ixz="7.491909403120313e-05" iyy="0.004300845324904466" iyz="-0.001639282882302524" izz="0.03564526236648863" />
    </inertial>
  </link>
  <joint name="left_arm_joint7" type="revolute">
    <parent link="left_arm_link6" />
    <child link="left_arm_link7" />
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="left_arm_flange">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.034698265456332505 0.05898549618617685 -0.00992027051995667" rpy="-1.406522643484337 1.1909635612044873 -0.892464375933522" />
      <mass value="3.192130731536584" />
      <inertia ixx="0.032640815974064076" ixy="-0.004218221880433458" ixz="-0.0022091563915412372" iyy="0.010508317115113772" iyz="-0.005171248821203445" izz="0.03279831857832719" />
    </inertial>
  </link>
  <joint name="left_arm_flange_joint" type="fixed">
    <parent link="left_arm_link7" />
    <child link="left_arm_flange" />
    <origin xyz="0 0 0.107" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="left_gripper_hand">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.08984010725502578 0.061857957359482046 -0.010807255605154303" rpy="-1.673603929059209 -1.6948833857649908 1.3770232346915714" />
      <mass value="1.1789094653526182" />
      <inertia ixx="0.0286824398723698" ixy="0.001121144240758043" ixz="0.0022544853453878052" iyy="0.017304791325228525" iyz="-0.004959173425302871" izz="0.0180940638300447" />
    </inertial>
  </link>
  <joint name="left_gripper_hand_joint" type="fixed">
    <parent link="left_arm_flange" />
    <child link="left_gripper_hand" />
    <origin xyz="0 0 0.107" rpy="0 0 -0.7853981633974483" />
  </joint>
  <link name="left_gripper_finger1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.007390958168585343 -0.043662986691506527 -0.0884819711594884" rpy="1.497120423384195 2.009782473690011 -1.427193567990198" />
      <mass value="2.4920783162314084" />
      <inertia ixx="0.027125813550191172" ixy="0.006325982997659464" ixz="-0.0031027415457270118" iyy="0.022355493332625046" iyz="-0.009141408746456057" izz="0.034215177968300446" />
    </inertial>
  </link>
  <joint name="left_gripper_finger_joint1" type="prismatic">
    <parent link="left_gripper_hand" />
    <child link="left_gripper_finger1" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
  </joint>
  <link name="left_gripper_finger2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.06883137174964513 -0.0771361311140071 0.022414454472348425" rpy="-2.2813694909020725 0.9476380147608348 -2.0701074654117955" />
      <mass value="3.068029683028778" />
      <inertia ixx="0.010188285947643828" ixy="0.0038672314641549424" ixz="-0.003289845762349533" iyy="0.015538872262962215" iyz="0.0003298775109439817" izz="0.01754552918189562" />
    </inertial>
  </link>
  <joint name="left_gripper_finger_joint2" type="prismatic">
    <parent link="left_gripper_hand" />
    <child link="left_gripper_finger2" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 -1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
    <mimic joint="left_gripper_finger_joint1" multiplier="1.0" offset="0.0" />
  </joint>
  <link name="left_gripper_knuckle">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.07202149251859974 -0.08272349748991144 -0.004061541576835401" rpy="-2.410063998180681 -1.1384818504111176 2.1810872366017113" />
      <mass value="1.7662782058127657" />
      <inertia ixx="0.04411920161176809" ixy="-0.015783939661320003" ixz="0.0010008216304968236" iyy="0.023428556433115467" iyz="-0.005120350101820824" izz="0.04321728293621593" />
    </inertial>
  </link>
  <joint name="left_gripper_knuckle_joint" type="revolute">
    <parent link="left_gripper_hand" />
    <child link="left_gripper_knuckle" />
    <origin xyz="0.0 0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.8" upper="0.8" effort="50" velocity="2" />
    <mimic joint="left_gripper_finger_joint1" multiplier="-12.5" offset="0.1" />
  </joint>
  <link name="left_gripper_tcp">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.007349896455893207 0.07185200066040251 -0.08982922937749792" rpy="-1.9376934684323595 1.5377728805058632 -1.9892986763608453" />
      <mass value="1.014008359057007" />
      <inertia ixx="0.02742747830262736" ixy="-0.004993948697758987" ixz="0.004292476817186492" iyy="0.021267738474901064" iyz="0.0077225068446607256" izz="0.023673247682031308" />
    </inertial>
  </link>
  <joint name="left_gripper_tcp_joint" type="fixed">
    <parent link="left_gripper_knuckle" />
    <child link="left_gripper_tcp" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="left_hand_palm">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.01857469415977442 -0.04589855646518726 -0.05544868178243041" rpy="2.5612499223326806 -2.909462241293613 1.1531797728990512" />
      <mass value="2.0196225729237054" />
      <inertia ixx="0.02089693969713517" ixy="-0.005199138515591501" ixz="-0.00558176531307802" iyy="0.03367332679957948" iyz="-0.0010208320131605208" izz="0.0179779562376638" />
    </inertial>
  </link>
  <joint name="left_hand_palm_joint" type="fixed">
    <parent link="left_arm_flange" />
    <child link="left_hand_palm" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="left_hand_f0_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.0044909002520930885 0.07465659258922391 -0.021100839232824062" rpy="-1.1968469014255219 -0.11991326947005376 -2.418657256682224" />
      <mass value="1.1228734443655148" />
      <inertia ixx="0.03578102373596747" ixy="0.00031382263533356034" ixz="0.001328405906203626" iyy="0.032510662275700354" iyz="-0.0035982464138390284" izz="0.030109453363805053" />
    </inertial>
  </link>
  <joint name="left_hand_f0_j1" type="revolute">
    <parent link="left_hand_palm" />
    <child link="left_hand_f0_l1" />
    <origin xyz="0.02 -0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="left_hand_f0_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.01227048621517865 0.08765115791842831 -0.09421918746183651" rpy="3.0962460318587253 2.401458115589204 -2.14827111613726" />
      <mass value="1.601045850691788" />
      <inertia ixx="0.027553551400311165" ixy="0.0030494393146583325" ixz="0.0034242318107390274" iyy="0.03901254978185865" iyz="-0.004447945227887955" izz="0.03305686445154465" />
    </inertial>
  </link>
  <joint name="left_hand_f0_j2" type="revolute">
    <parent link="left_hand_f0_l1" />
    <child link="left_hand_f0_l2" />
    <origin xyz="0 0 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="left_hand_f1_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="left_hand_f1_j1" type="revolute">
    <parent link="left_hand_palm" />
    <child link="left_hand_f1_l1" />
    <origin xyz="0.02 0.0 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="left_hand_f1_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.05302693776192633 0.08797772181654992 -0.098067383773942" rpy="3.0374495995818087 -2.30209505113843 -1.4190960418611853" />
      <mass value="0.3962176511555435" />
      <inertia ixx="0.052284485748423724" ixy="3.786035447313173e-05" ixz="0.008591543854446628" iyy="0.0260347146335897" iyz="-0.01094829434489952" izz="0.04074194329061888" />
    </inertial>
  </link>
  <joint name="left_hand_f1_j2" type="revolute">
    <parent link="left_hand_f1_l1" />
    <child link="left_hand_f1_l2" />
    <origin xyz="0 0 0.04" rpy="0.1 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="left_hand_f2_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.081219382278652 0.0326983246452876 -0.01607625967286261" rpy="1.6040443623126377 -1.0036967340176908 1.656963525640502" />
      <mass value="0.41092810144649716" />
      <inertia ixx="0.03648521547593668" ixy="-0.0027000263080459593" ixz="0.0051569427988974485" iyy="0.022881365005051685" iyz="0.006439956049828349" izz="0.025803790838197303" />
    </inertial>
  </link>
  <joint name="left_hand_f2_j1" type="revolute">
    <parent link="left_hand_palm" />
    <child link="left_hand_f2_l1" />
    <origin xyz="0.02 0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="left_hand_f2_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.028601757038283604 -0.012778345929703838 -0.07179810462185794" rpy="-0.31563349381413897 2.25863436646119 0.6969919228636305" />
      <mass value="2.9808294953402954" />
      <inertia ixx="0.01851633377523437" ixy="-0.004183964600191809" ixz="0.013281588482336773" iyy="0.02898248153527534" iyz="0.005401421977233336" izz="0.018653574340794708" />
    </inertial>
  </link>
  <joint name="left_hand_f2_j2" type="revolute">
    <parent link="left_hand_f2_l1" />
    <child link="left_hand_f2_l2" />
    <origin xyz="0 0 0.04" rpy="0.2 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_hip1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.025511552943913635 0.08041675231812792 -0.03915667067298359" rpy="-2.2097847718028563 -2.5666823197083986 -2.855239239106095" />
      <mass value="2.1790510475205958" />
      <inertia ixx="0.013106989264260708" ixy="-0.0017888231939600873" ixz="0.0028838226678152743" iyy="0.019488365554805084" iyz="-0.0023837429697774384" izz="0.017303866014615574" />
    </inertial>
  </link>
  <joint name="left_leg_hip_yaw" type="revolute">
    <parent link="pelvis" />
    <child link="left_leg_hip1" />
    <origin xyz="0 0.09 -0.06" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_hip2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.09754424602728295 0.08077708012602455 -0.09739666332766253" rpy="-2.262380527923643 2.276213206991941 2.579396417506084" />
      <mass value="1.8917453538907796" />
      <inertia ixx="0.03377701705060297" ixy="-0.013633923505541653" ixz="0.003972647197236845" iyy="0.024528970647191974" iyz="0.0016636567173146561" izz="0.05592964033572451" />
    </inertial>
  </link>
  <joint name="left_leg_hip_roll" type="revolute">
    <parent link="left_leg_hip1" />
    <child link="left_leg_hip2" />
    <origin xyz="0 0 -0.05" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.5" upper="0.5" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_thigh">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.0532972204526595 -0.07005222047989164 0.01672573968011637" rpy="-0.14159792060572007 2.717091199194389 -0.6766375388190196" />
      <mass value="0.32605402805929673" />
      <inertia ixx="0.003372430492697055" ixy="0.0006002034125689759" ixz="0.0006559790702444113" iyy="0.0059043650179984065" iyz="0.0008674216436694253" izz="0.005641499802594809" />
    </inertial>
  </link>
  <joint name="left_leg_hip_pitch" type="revolute">
    <parent link="left_leg_hip2" />
    <child link="left_leg_thigh" />
    <origin xyz="0 0.02 0" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="0.9" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_shank">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.015281793606261515 -0.08629422410820271 0.0008700719997778855" rpy="2.485454429402207 -2.1558514670300952 -1.7952646076542798" />
      <mass value="2.2561752301893794" />
      <inertia ixx="0.02770833208236929" ixy="-0.0010359991898771107" ixz="0.0021512017857552635" iyy="0.01592614871047826" iyz="0.011075029501540745" izz="0.01496528951998828" />
    </inertial>
  </link>
  <joint name="left_leg_knee" type="revolute">
    <parent link="left_leg_thigh" />
    <child link="left_leg_shank" />
    <origin xyz="0.0 0 -0.4" rpy="0.0 0.05 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="2.4" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_ankle">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.02815357622786617 -0.05655360811806989 0.08505731007522724" rpy="0.10256605836511534 -0.005520900822187258 1.6029778007801898" />
      <mass value="3.1649953305679395" />
      <inertia ixx="0.022142770074678" ixy="-0.0003074023170345475" ixz="0.002089949475610975" iyy="0.03195478870820677" iyz="-0.005879900298478302" izz="0.02627522979625522" />
    </inertial>
  </link>
  <joint name="left_leg_ankle_pitch" type="revolute">
    <parent link="left_leg_shank" />
    <child link="left_leg_ankle" />
    <origin xyz="0 0 -0.38" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.0" upper="0.8" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_foot">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.019755885927707204 -0.043739218392828794 0.011996721149766243" rpy="-2.6005596076094424 -2.965714120225593 -1.8051248561530466" />
      <mass value="0.9183410286299534" />
      <inertia ixx="0.028650975531906014" ixy="0.004070448055443549" ixz="-0.0032562672323881996" iyy="0.046604384734314865" iyz="0.004201565481015224" izz="0.03211536301500822" />
    </inertial>
  </link>
  <joint name="left_leg_ankle_roll" type="revolute">
    <parent link="left_leg_ankle" />
    <child link="left_leg_foot" />
    <origin xyz="0 0 -0.02" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.4" upper="0.4" effort="50" velocity="2" />
  </joint>
  <link name="left_leg_sole">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.0997427497418504 -0.06885237798749369 -0.09476836033521029" rpy="-3.04599259886729 -2.0489735285748583 -0.5001048215825543" />
      <mass value="0.31792619069174927" />
      <inertia ixx="0.03879182272045638" ixy="0.005183369456518829" ixz="-0.004988355755815648" iyy="0.03709789489711253" iyz="0.00495818082843421" izz="0.039946966273212176" />
    </inertial>
  </link>
  <joint name="left_leg_sole_joint" type="fixed">
    <parent link="left_leg_foot" />
    <child link="left_leg_sole" />
    <origin xyz="0.03 0 -0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="right_arm_link1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.04371189309912065 0.055121848922502464 0.06477679109981879" rpy="2.73363507582292 0.6780193968260515 -2.007022272956584" />
      <mass value="3.752239243268735" />
      <inertia ixx="0.007833775970749957" ixy="-0.0005381617119036363" ixz="0.0014899515194924022" iyy="0.005955755203566092" iyz="0.00041123262848634444" izz="0.007590298719050022" />
    </inertial>
  </link>
  <joint name="right_arm_joint1" type="revolute">
    <parent link="torso" />
    <child link="right_arm_link1" />
    <origin xyz="0 -0.22 0.35" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.03054896911272545 0.07246661650125016 -0.09358397197817743" rpy="1.8316089000059819 -2.5756108632394996 -1.7311540497780264" />
      <mass value="1.746212322015519" />
      <inertia ixx="0.011721332058371989" ixy="-0.003665813187624555" ixz="-0.004833556420978407" iyy="0.042451841663087506" iyz="-0.000997010390289588" izz="0.04299557095858642" />
    </inertial>
  </link>
  <joint name="right_arm_joint2" type="revolute">
    <parent link="right_arm_link1" />
    <child link="right_arm_link2" />
    <origin xyz="0 0 0.333" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-1.76" upper="1.76" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link3">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.045925823934364646 -0.05962311926210267 0.09325201668409974" rpy="0.020203024715498064 2.4378475669356554 -2.146482173996941" />
      <mass value="1.4775752541271554" />
      <inertia ixx="0.03357812522762851" ixy="0.005019726878413218" ixz="-6.396252103801773e-05" iyy="0.026736111962598067" iyz="-0.006137297677075072" izz="0.03289823028675311" />
    </inertial>
  </link>
  <joint name="right_arm_joint3" type="revolute">
    <parent link="right_arm_link2" />
    <child link="right_arm_link3" />
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link4">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.041782797610635025 -0.07529074660028585 0.06179020760424328" rpy="-1.8668134582681628 2.8664606355130644 2.4989908451010905" />
      <mass value="2.07683654124237" />
      <inertia ixx="0.04017777413848902" ixy="-0.002719964119059585" ixz="0.003179743048100889" iyy="0.01538568220059835" iyz="-0.007866731013010528" izz="0.04567823096554663" />
    </inertial>
  </link>
  <joint name="right_arm_joint4" type="revolute">
    <parent link="right_arm_link3" />
    <child link="right_arm_link4" />
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.07" upper="-0.07" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link5">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="right_arm_joint5" type="revolute">
    <parent link="right_arm_link4" />
    <child link="right_arm_link5" />
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link6">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.09933523694786253 0.001187305127130056 0.005671426598491541" rpy="-0.030761328468021265 -1.873617642515915 -2.320241319658967" />
      <mass value="2.762465155920966" />
      <inertia ixx="0.03423988234020857" ixy="8.514882245503541e-05" ixz="-0.002209151530934505" iyy="0.03300056007095463" iyz="-0.0006313201657039462" izz="0.03189171271834662" />
    </inertial>
  </link>
  <joint name="right_arm_joint6" type="revolute">
    <parent link="right_arm_link5" />
    <child link="right_arm_link6" />
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-0.02" upper="3.75" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_link7">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.07906440511032704 0.04099744499272889 0.0939100713884356" rpy="1.472548887362679 -1.1969428673850462 -2.3513876726477725" />
      <mass value="3.465859389190268" />
      <inertia ixx="0.009655458878026409" ixy="-0.0009266992132568866" ixz="-0.0009493902501776553" iyy="0.010085015615571251" iyz="0.0008994280379157872" izz="0.010498154705518462" />
    </inertial>
  </link>
  <joint name="right_arm_joint7" type="revolute">
    <parent link="right_arm_link6" />
    <child link="right_arm_link7" />
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2" />
  </joint>
  <link name="right_arm_flange">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.044394120750033766 0.020635525784993836 -0.03083606282503444" rpy="-1.7534571747604468 2.841174335280656 -2.689559428751534" />
      <mass value="2.4221754507261966" />
      <inertia ixx="0.017491290229296737" ixy="-0.0006563814854391751" ixz="0.0020382880378300608" iyy="0.01739705749413911" iyz="0.004659204134029718" izz="0.0056992658907160315" />
    </inertial>
  </link>
  <joint name="right_arm_flange_joint" type="fixed">
    <parent link="right_arm_link7" />
    <child link="right_arm_flange" />
    <origin xyz="0 0 0.107" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="right_gripper_hand">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.08325300078215647 -0.010547225516783706 -0.045791211698450934" rpy="-2.6471715952088606 -2.2645108250234705 1.88225482507511" />
      <mass value="1.6958958284207524" />
      <inertia ixx="0.045996847161163" ixy="0.00038013096478165697" ixz="0.004257594267023219" iyy="0.019634875195075462" iyz="-0.0016149153846826574" izz="0.052098606601418206" />
    </inertial>
  </link>
  <joint name="right_gripper_hand_joint" type="fixed">
    <parent link="right_arm_flange" />
    <child link="right_gripper_hand" />
    <origin xyz="0 0 0.107" rpy="0 0 -0.7853981633974483" />
  </joint>
  <link name="right_gripper_finger1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.09187794517646472 0.011594416348815056 0.010354452607973824" rpy="1.6113015775708384 1.4147555636820108 -1.8401776526510802" />
      <mass value="2.184527011534091" />
      <inertia ixx="0.024523727056454052" ixy="-0.008624382692523552" ixz="0.005280410396182781" iyy="0.03556077568010252" iyz="0.004820561004638593" izz="0.046952479109997974" />
    </inertial>
  </link>
  <joint name="right_gripper_finger_joint1" type="prismatic">
    <parent link="right_gripper_hand" />
    <child link="right_gripper_finger1" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
  </joint>
  <link name="right_gripper_finger2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.08742960186349513 -0.002080338739243362 0.05593740477347103" rpy="-2.551352487852892 -1.7610576491635166 -1.1291484552519218" />
      <mass value="2.9981978044185134" />
      <inertia ixx="0.005766483257254389" ixy="-0.006016361034215539" ixz="0.0014396522680816955" iyy="0.016011804814505964" iyz="0.0007336339290577289" izz="0.019144699444967436" />
    </inertial>
  </link>
  <joint name="right_gripper_finger_joint2" type="prismatic">
    <parent link="right_gripper_hand" />
    <child link="right_gripper_finger2" />
    <origin xyz="0 0.0 0.0584" rpy="0.0 0.0 0.0" />
    <axis xyz="0 -1 0" />
    <limit lower="0.0" upper="0.04" effort="50" velocity="2" />
    <mimic joint="right_gripper_finger_joint1" multiplier="1.0" offset="0.0" />
  </joint>
  <link name="right_gripper_knuckle">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.014015635779704744 -0.018566304683911225 -0.08353618274116864" rpy="2.250023662789439 1.001644229416737 -1.3201825739570388" />
      <mass value="1.9890865055625107" />
      <inertia ixx="0.0319089039548663" ixy="0.007170716957480317" ixz="0.00840363230108637" iyy="0.028021771234434053" iyz="-0.012367554381670762" izz="0.021351162984026534" />
    </inertial>
  </link>
  <joint name="right_gripper_knuckle_joint" type="revolute">
    <parent link="right_gripper_hand" />
    <child link="right_gripper_knuckle" />
    <origin xyz="0.0 0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.8" upper="0.8" effort="50" velocity="2" />
    <mimic joint="right_gripper_finger_joint1" multiplier="-12.5" offset="0.1" />
  </joint>
  <link name="right_gripper_tcp">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.08049749251557628 0.09518769424811346 0.07791083770964413" rpy="2.0492013100069766 2.030453413637841 -0.8555225756963734" />
      <mass value="2.8154206593097304" />
      <inertia ixx="0.025144468158926486" ixy="0.0006792194330724486" ixz="-0.01443741123278599" iyy="0.034912467602264505" iyz="0.0002146156705684244" izz="0.021009934336235124" />
    </inertial>
  </link>
  <joint name="right_gripper_tcp_joint" type="fixed">
    <parent link="right_gripper_knuckle" />
    <child link="right_gripper_tcp" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="right_hand_palm">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.07530862339400857 0.03591319517943753 -0.0009060811569891747" rpy="-0.7346915345528129 0.5902118852821072 -2.9847886034825355" />
      <mass value="0.8215240768974246" />
      <inertia ixx="0.02204888722471675" ixy="-0.00018944859884700092" ixz="0.0011272851608984348" iyy="0.05379642130362724" iyz="-0.0046945149772476755" izz="0.05499416288700411" />
    </inertial>
  </link>
  <joint name="right_hand_palm_joint" type="fixed">
    <parent link="right_arm_flange" />
    <child link="right_hand_palm" />
    <origin xyz="0 0 0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <link name="right_hand_f0_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.053454320916799206 0.04494980504418819 -0.08931235375753871" rpy="-2.837270171742568 -1.2837546944441738 0.446273545170329" />
      <mass value="1.2094741772072968" />
      <inertia ixx="0.016291499958769738" ixy="-0.00407071856554607" ixz="-0.004902951187646896" iyy="0.011424693582792708" iyz="-0.0065463485313326875" izz="0.014743047971061922" />
    </inertial>
  </link>
  <joint name="right_hand_f0_j1" type="revolute">
    <parent link="right_hand_palm" />
    <child link="right_hand_f0_l1" />
    <origin xyz="0.02 -0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="right_hand_f0_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.07390242689871718 -0.012797188498617287 -0.03545531975385077" rpy="-1.5261828614488473 -2.547300305461483 0.7077763189315469" />
      <mass value="3.228612767312341" />
      <inertia ixx="0.020820996464207386" ixy="-0.0032729843389726516" ixz="-0.00043136497165236344" iyy="0.04097898797435176" iyz="0.003051736795681821" izz="0.02418168268838069" />
    </inertial>
  </link>
  <joint name="right_hand_f0_j2" type="revolute">
    <parent link="right_hand_f0_l1" />
    <child link="right_hand_f0_l2" />
    <origin xyz="0 0 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="right_hand_f1_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.0011837243657701613 0.01793340559526327 -0.059296184115200906" rpy="0.41312008402685807 -1.5240779408666238 2.652639065098077" />
      <mass value="2.923138937330731" />
      <inertia ixx="0.01852635978108191" ixy="-0.00023869234943460445" ixz="0.000417268124294772" iyy="0.012483080530550682" iyz="-0.0007505282037343273" izz="0.023767145215993993" />
    </inertial>
  </link>
  <joint name="right_hand_f1_j1" type="revolute">
    <parent link="right_hand_palm" />
    <child link="right_hand_f1_l1" />
    <origin xyz="0.02 0.0 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="right_hand_f1_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.02318204590030086 -0.01620814433638862 0.008570900276016147" rpy="-0.7435099988492762 2.233849554521006 0.9102525276875131" />
      <mass value="1.2468194944932287" />
      <inertia ixx="0.010592449252105481" ixy="0.0008573682680539739" ixz="0.0002559702355201042" iyy="0.01130691739283048" iyz="0.00034125214096070324" izz="0.010106501902134723" />
    </inertial>
  </link>
  <joint name="right_hand_f1_j2" type="revolute">
    <parent link="right_hand_f1_l1" />
    <child link="right_hand_f1_l2" />
    <origin xyz="0 0 0.04" rpy="0.1 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="right_hand_f2_l1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="right_hand_f2_j1" type="revolute">
    <parent link="right_hand_palm" />
    <child link="right_hand_f2_l1" />
    <origin xyz="0.02 0.03 0.04" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.2" upper="1.6" effort="50" velocity="2" />
  </joint>
  <link name="right_hand_f2_l2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.014072545404414785 0.014884355083950848 -0.023186637730089152" rpy="-2.4162328893610328 -3.03262009199084 2.5589981418829355" />
      <mass value="0.8439552418926148" />
      <inertia ixx="0.027828647081700485" ixy="0.0033341017767700197" ixz="-0.0029939038022364834" iyy="0.025826613945876604" iyz="0.000457343513625568" izz="0.03797565058141869" />
    </inertial>
  </link>
  <joint name="right_hand_f2_j2" type="revolute">
    <parent link="right_hand_f2_l1" />
    <child link="right_hand_f2_l2" />
    <origin xyz="0 0 0.04" rpy="0.2 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="1.8" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_hip1">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.049728011450786175 -0.016600371128422678 -0.06882611085044231" rpy="-0.3866649734609888 1.5502132875411796 0.20291724742098216" />
      <mass value="1.306859274772943" />
      <inertia ixx="0.0053364222782006235" ixy="0.0028379829018961573" ixz="0.00602649752940373" iyy="0.02605781684397589" iyz="-0.0003225614031109415" izz="0.022706623175335203" />
    </inertial>
  </link>
  <joint name="right_leg_hip_yaw" type="revolute">
    <parent link="pelvis" />
    <child link="right_leg_hip1" />
    <origin xyz="0 -0.09 -0.06" rpy="0.0 0.0 0.0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_hip2">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.05711937522530648 -0.09320111315522317 -0.02457499858775851" rpy="-3.0489062469801 -2.393681225304921 1.361736369645027" />
      <mass value="1.4831673373203522" />
      <inertia ixx="0.02124302975614136" ixy="0.0032190712118564595" ixz="-0.005568014250599675" iyy="0.02160984451861403" iyz="-0.0051752566629617875" izz="0.026046340105557307" />
    </inertial>
  </link>
  <joint name="right_leg_hip_roll" type="revolute">
    <parent link="right_leg_hip1" />
    <child link="right_leg_hip2" />
    <origin xyz="0 0 -0.05" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.5" upper="0.5" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_thigh">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.07117536194075205 0.07273956222113595 -0.05346476079710816" rpy="3.000848756937109 2.1865599873539416 -2.8414758419811257" />
      <mass value="2.624777983788342" />
      <inertia ixx="0.026994615733647684" ixy="-0.00560437953657142" ixz="0.012551581868312116" iyy="0.02962084715820459" iyz="0.009044256156242946" izz="0.014418791374322216" />
    </inertial>
  </link>
  <joint name="right_leg_hip_pitch" type="revolute">
    <parent link="right_leg_hip2" />
    <child link="right_leg_thigh" />
    <origin xyz="0 -0.02 0" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.2" upper="0.9" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_shank">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.016103786268573367 0.032887187157621456 0.0675581909932734" rpy="3.0595683395401654 -2.0158446301073427 2.0935902272186864" />
      <mass value="3.972660846266428" />
      <inertia ixx="0.025796354810050708" ixy="0.004635383552017357" ixz="-0.0008831072171779635" iyy="0.004941387936326725" iyz="-0.0006149896393164338" izz="0.02777333537227592" />
    </inertial>
  </link>
  <joint name="right_leg_knee" type="revolute">
    <parent link="right_leg_thigh" />
    <child link="right_leg_shank" />
    <origin xyz="0.0 0 -0.4" rpy="0.0 0.05 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="0.0" upper="2.4" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_ankle">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="0.008271551159669183 -0.08484801622936877 -0.020737907695392452" rpy="-0.8397615798103124 1.0589029490554838 2.465468389068791" />
      <mass value="3.6275376727259316" />
      <inertia ixx="0.028043205646382883" ixy="-0.005236076381730304" ixz="0.00013534655836895313" iyy="0.0074214364431451595" iyz="-0.00022583916977036663" izz="0.029638469594752487" />
    </inertial>
  </link>
  <joint name="right_leg_ankle_pitch" type="revolute">
    <parent link="right_leg_shank" />
    <child link="right_leg_ankle" />
    <origin xyz="0 0 -0.38" rpy="0.0 0.0 0.0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.0" upper="0.8" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_foot">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
  </link>
  <joint name="right_leg_ankle_roll" type="revolute">
    <parent link="right_leg_ankle" />
    <child link="right_leg_foot" />
    <origin xyz="0 0 -0.02" rpy="0.0 0.0 0.0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.4" upper="0.4" effort="50" velocity="2" />
  </joint>
  <link name="right_leg_sole">
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1" />
      </geometry>
    </visual>
    <inertial>
      <origin xyz="-0.06526152530993153 -0.03225014829168889 0.08152480945937615" rpy="-1.9100015294879924 -0.6316643909490054 -1.2506253305700639" />
      <mass value="1.224567072003781" />
      <inertia ixx="0.011597042956580523" ixy="-5.1867395320326716e-05" ixz="0.004098488682664667" iyy="0.036809024740428055" iyz="-0.002102456402708912" izz="0.03921139231721234" />
    </inertial>
  </link>
  <joint name="right_leg_sole_joint" type="fixed">
    <parent link="right_leg_foot" />
    <child link="right_leg_sole" />
    <origin xyz="0.03 0 -0.05" rpy="0.0 0.0 0.0" />
  </joint>
  <gazebo reference="pelvis">
    <sensor type="imu" name="imu" />
  </gazebo>
</robot>
