"""Control-point spline bases (spec section 3.1).

A distribution along the body is an interpolating spline through values at uniformly spaced
control points; as the spline is linear in those values, it is ``B @ c`` with a basis matrix
``B`` whose column ``k`` is the spline through the unit vector ``e_k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline


@dataclass(frozen=True)
class ControlSpline:
    """Interpolating spline basis over ``n_control`` uniformly spaced points on [0, length].

    Attributes
    ----------
    s_control : (n_control,) control-point positions [m]
    free : (n_free,) indices of the control values that are unknowns (ends excluded when fixed)
    degree : int (5: quintic, the method's choice)
    """

    length: float
    n_control: int = 12
    degree: int = 5
    fixed_ends: bool = True

    def __post_init__(self):
        if self.n_control < self.degree + 1:
            raise ValueError(f"{self.n_control} control points cannot carry a degree-{self.degree} spline")

    @property
    def s_control(self):
        return np.linspace(0.0, self.length, self.n_control)

    @property
    def free(self):
        idx = np.arange(self.n_control)
        return idx[1:-1] if self.fixed_ends else idx

    def basis(self, s, derivative=0):
        """Basis matrix (len(s), n_free) of the spline (or its derivative) at ``s`` [m]."""
        spl = make_interp_spline(self.s_control, np.eye(self.n_control), k=self.degree)
        if derivative:
            spl = spl.derivative(derivative)
        return spl(np.asarray(s, float))[:, self.free]

    def full_values(self, c_free):
        """Control values including the fixed (zero) ends, shape (..., n_control)."""
        c_free = np.asarray(c_free)
        out = np.zeros(c_free.shape[:-1] + (self.n_control,))
        out[..., self.free] = c_free
        return out
