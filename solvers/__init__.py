"""Inverse kinematics and trajectory optimisation on geosem_jax models: batched LM in JAX,
and IPOPT through CasADi."""

from solvers._collision import CollisionAvoidance as CollisionAvoidance
from solvers._ik_casadi import solve_ik_casadi as solve_ik_casadi
from solvers._ik_jax import solve_ik as solve_ik
from solvers._options import IKOptions as IKOptions
from solvers._problem import IKSolution as IKSolution
from solvers._targets import AxisTarget as AxisTarget
from solvers._targets import Weighted as Weighted
from solvers._trajectory import Trajectory as Trajectory
from solvers._trajectory import TrajectoryOptions as TrajectoryOptions
from solvers._trajectory import solve_trajectory as solve_trajectory
