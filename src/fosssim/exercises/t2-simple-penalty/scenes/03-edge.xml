<scene>
  <description text="Balls hit two edges: one with both ends free, one with a fixed end."/>
  <duration time="0.6"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="simple" COR="1"/>
  <particle m="2" px="-0.5" py="0" vx="0" vy="0" fixed="0" radius="0.05"/>
  <particle m="1" px="0.7" py="0" vx="0" vy="0" fixed="0" radius="0.05"/>
  <particle m="1" px="0.3" py="0.6" vx="0" vy="-3" fixed="0" radius="0.1"/>
  <particle m="1" px="-0.5" py="-1" vx="0" vy="0" fixed="1" radius="0.05"/>
  <particle m="0.5" px="0.5" py="-1" vx="0" vy="0" fixed="0" radius="0.05"/>
  <particle m="1" px="0.2" py="-1.5" vx="0" vy="3" fixed="0" radius="0.1"/>
  <edge i="0" j="1" radius="0.05"/>
  <edge i="3" j="4" radius="0.05"/>
</scene>
