<scene>
  <duration time="0.5"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <particle m="1" px="0" py="0" vx="3" vy="1" fixed="0"/>
  <particle m="2" px="0" py="1" vx="-2" vy="2" fixed="0"/>
  <quadraticdrag c="0.7"/>
</scene>
