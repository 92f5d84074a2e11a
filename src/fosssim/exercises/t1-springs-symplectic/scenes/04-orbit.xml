<scene>
  <description text="A light body orbiting a heavy one."/>
  <duration time="2.0"/>
  <integrator type="symplectic-euler" dt="0.005"/>
  <particle m="10" px="0" py="0" vx="0" vy="-0.1" fixed="0"/>
  <particle m="1" px="1" py="0" vx="0" vy="3" fixed="0"/>
  <gravitationalforce i="0" j="1" G="1"/>
</scene>
