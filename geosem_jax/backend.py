"""The public face of the backend adapter: elementwise maths for JAX arrays and CasADi graphs.

Every Lie-group formula of ``geosem_jax`` is written once on components and calls only a
[`Backend`][]; layers built on top (the ``solvers`` package, users' own costs) write their
formulas the same way, so one formula serves ``jax.numpy`` arrays and CasADi ``SX``/``MX``:

```python
ops = gs.backend.backend_for(pose.coordinates.translation())
distance = ops.sqrt(sum(c * c for c in ops.unstack(delta, 3)))
```

``backend_for(*values)`` picks CasADi when any value is a CasADi object (CasADi is imported
only then) and JAX otherwise; ``is_casadi(value)`` tells by type, without importing CasADi.
"""

from geosem_jax._backend import JAX as JAX
from geosem_jax._backend import Backend as Backend
from geosem_jax._backend import backend_for as backend_for
from geosem_jax._backend import is_casadi as is_casadi

__all__ = ["JAX", "Backend", "backend_for", "is_casadi"]
