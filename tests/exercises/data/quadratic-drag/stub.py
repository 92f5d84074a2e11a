import fosssim
from fosssim import Param


@fosssim.register_force
class QuadraticDrag(fosssim.InstanceForce):
    xml_name = "quadraticdrag"
    params = (Param("c", rule="nonnegative"),)

    def gradient(self, x, v, p):
        raise NotImplementedError("fill in QuadraticDrag.gradient")
