<mujoco model="small">
  <!-- Hinge and ball joints, default classes, a wrapping cylinder and a
       side site, an equality coupling, and elements the import reports as
       unsupported (motor, fixed tendon, connect, sensor). -->
  <compiler angle="degree"/>
  <default>
    <joint armature="0.01" damping="0.1"/>
    <default class="muscle">
      <muscle ctrllimited="true" ctrlrange="0 1" scale="200"/>
    </default>
    <default class="bone">
      <geom type="capsule" size="0.01 0.1" rgba="0.9 0.9 0.8 1"/>
    </default>
  </default>
  <worldbody>
    <body name="a" pos="0 0 1" childclass="bone">
      <joint name="j" axis="0 1 0" range="-90 90"/>
      <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.01"/>
      <site name="s1" pos="0.02 0 -0.1"/>
      <geom name="g" type="sphere" size="0.02"/>
      <body name="b" pos="0 0 -0.3" euler="0 90 0">
        <joint name="k" axis="0 1 0" range="0 150"/>
        <joint name="k2" type="ball" range="0 45"/>
        <inertial pos="0 0 -0.1" mass="1" diaginertia="0.01 0.01 0.01" quat="1 0 0 0"/>
        <geom name="wrap" type="cylinder" size="0.02 0.05" euler="90 0 0"/>
        <site name="side" pos="0.05 0 0"/>
        <site name="s2" pos="0.02 0 -0.05"/>
      </body>
    </body>
    <site name="s0" pos="0.03 0 1.05"/>
  </worldbody>
  <tendon>
    <spatial name="t"><site site="s0"/><site site="s1"/><geom geom="wrap" sidesite="side"/><site site="s2"/></spatial>
    <spatial name="t2" range="0.1 0.5"><site site="s1"/><site site="s2"/></spatial>
    <fixed name="f"><joint joint="j" coef="1"/></fixed>
  </tendon>
  <actuator>
    <muscle name="m" tendon="t" force="100" class="muscle"/>
    <muscle name="m2" tendon="t2" force="-1" lengthrange="0.1 0.4" class="muscle"/>
    <general name="g2" tendon="t2" dyntype="muscle" gainprm="0.75 1.05 -1 200"/>
    <motor name="drive" joint="j"/>
    <muscle name="mf" tendon="f" force="50"/>
  </actuator>
  <equality>
    <joint joint1="k" joint2="j" polycoef="0 0.5 0 0 0"/>
    <connect body1="a" body2="b" anchor="0 0 0"/>
  </equality>
  <sensor><jointpos joint="j"/></sensor>
</mujoco>
