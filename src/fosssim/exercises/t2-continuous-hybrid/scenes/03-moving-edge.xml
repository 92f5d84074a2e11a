<scene>
  <description text="A ball and a moving, turning edge meet within a step; below, a ball overlapping a resting edge moves away from it."/>
  <duration time="0.3"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="continuous-time" COR="1"/>
  <particle m="1" px="-0.5" py="0.2" vx="0" vy="-10" fixed="0" radius="0.05"/>
  <particle m="1" px="0.5" py="0.25" vx="0" vy="-14" fixed="0" radius="0.05"/>
  <particle m="1" px="0.1" py="0.7" vx="1" vy="-25" fixed="0" radius="0.05"/>
  <particle m="1" px="-0.5" py="-1" vx="0" vy="0" fixed="1" radius="0.05"/>
  <particle m="1" px="0.5" py="-1" vx="0" vy="0" fixed="1" radius="0.05"/>
  <particle m="1" px="0.1" py="-1.08" vx="0.2" vy="-1" fixed="0" radius="0.05"/>
  <edge i="0" j="1" radius="0.05"/>
  <edge i="3" j="4" radius="0.05"/>
</scene>
