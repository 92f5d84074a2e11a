"""A force written for all its instances at once (the vectorized form, as the built-ins are).

<wind strength="2"/> in a scene pushes every free particle to the right with that
force. There is no energy (has_energy False: the force is not conservative in the
scene's sense) and no Hessian. ``instances`` holds every <wind> element's
parameters; ``self.column`` gives one parameter of all of them as an array.
"""

import numpy as np

import fosssim


@fosssim.register_force
class Wind(fosssim.Force):
    """A constant push to the right on every particle."""

    xml_name = "wind"
    params = (fosssim.Param("strength", rule="nonnegative", doc="force per particle"),)
    has_energy = False
    has_hess_x = False

    def __init__(self, instances, system):
        super().__init__(instances, system)
        self.strength = self.column(instances, "strength")  # shape (K,), K <wind> elements

    def add_gradient(self, x, v, grad):
        # grad is dU/dx, so a force F adds -F: every x component gets -sum(strength).
        grad[0::2] -= np.sum(self.strength)
