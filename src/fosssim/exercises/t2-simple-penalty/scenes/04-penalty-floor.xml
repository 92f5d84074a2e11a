<scene>
  <description text="Penalty springs: a ball lands on the floor, another on top of it."/>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.005"/>
  <collision type="penalty" k="500" thickness="0.02"/>
  <particle m="1" px="0" py="0.3" vx="0" vy="0" fixed="0" radius="0.1"/>
  <particle m="0.5" px="0.05" py="0.7" vx="0" vy="0" fixed="0" radius="0.1"/>
  <halfplane px="0" py="0" nx="0" ny="2"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
