<scene>
  <description text="Hybrid handling: balls pile up in a V between two walls."/>
  <duration time="0.5"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <collision type="hybrid" COR="0.5" maxiters="3" k="10" thickness="0.01"/>
  <particle m="1" px="0" py="0.3" vx="0" vy="-6" fixed="0" radius="0.1"/>
  <particle m="1" px="0.05" py="0.6" vx="0" vy="-8" fixed="0" radius="0.1"/>
  <particle m="1" px="-0.05" py="0.9" vx="0" vy="-10" fixed="0" radius="0.1"/>
  <halfplane px="0" py="0" nx="1" ny="1"/>
  <halfplane px="0" py="0" nx="-1" ny="1"/>
  <simplegravity fx="0" fy="-9.81"/>
</scene>
