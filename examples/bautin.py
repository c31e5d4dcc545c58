"""The Bautin (generalised Hopf) normal form: a model none of the papers has, with every
answer in closed form.  Used by the tests through the Python API and the CLI.

In polar coordinates, x = r cos(phi), y = r sin(phi),

    r' = r (mu + beta r^2 - r^4),      phi' = 1,

so for beta > 0 (here beta = 1):

* the origin is the only equilibrium; its eigenvalues are mu +- i, so a Hopf point (HB)
  sits at mu = 0 with omega = 1; it is subcritical, with first Lyapunov coefficient
  l1 = 2 beta in Kuznetsov's convention with |q| = 1 (x = z q + conj(z q) makes
  |x|^2 = 2 |z|^2, so r' = beta r^3 is |z|' = 2 beta |z|^3), equal to MATCONT's at omega = 1;
* the cycles are the circles r^2 = (beta +- sqrt(beta^2 + 4 mu)) / 2 with period 2 pi;
  the two families meet at a fold of cycles (LPC) at mu = -beta^2 / 4, r^2 = beta / 2;
* the non-trivial Floquet multiplier of the cycle of radius r is
  exp(2 pi (mu + 3 beta r^2 - 5 r^4)): the small cycles are unstable, the large ones
  stable.

Run it with::

    workbench continue examples/bautin.py --param mu --range -0.5 0.5 --x0 0,0
"""

import casadi as ca

import workbench as wb


def model():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    mu, beta = ca.SX.sym("mu"), ca.SX.sym("beta")
    r2 = x ** 2 + y ** 2
    g = mu + beta * r2 - r2 ** 2
    return wb.Model.from_expressions(
        name="bautin-normal-form",
        states={"x": x, "y": y},
        parameters={"mu": (mu, -0.5, {"description": "unfolding parameter"}),
                    "beta": (beta, 1.0, {"description": "cubic coefficient (l1 = 2 beta)",
                                         "lower": 0.0, "lower_strict": False})},
        rhs=[g * x - y, x + g * y],
        description="Bautin normal form, Kuznetsov 2004, Sect. 8.3",
        reference="Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., (8.19)",
    )
