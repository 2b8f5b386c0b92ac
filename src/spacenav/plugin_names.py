"""The names of the built-in plug-ins, for what must not import them: the command line's help.

``spacenav --help`` has to answer in a fraction of a second, and the agents and Pc methods pull in
numba, scipy and cma (about 2 s). Their registries (:data:`spacenav.agents.AGENTS`,
:data:`spacenav.collision.PC_METHODS`) stay the truth, names are checked where they are looked up;
``tests/test_cli.py`` checks that these lists are the registries' built-ins, in their order.
"""

#: the agents of :data:`spacenav.agents.AGENTS`, in registration order
AGENT_NAMES = ("auto", "nn", "nn-auto", "baseline", "gs", "gs-ce", "ce-in-track-half", "ce-in-track-auto",
               "ce-in-plane-half", "ce-in-plane-auto", "ce-out-of-plane-half", "ce-out-of-plane-auto", "cmaes")
#: the agent used when none is named (CLI, web, batch, benchmark reference)
DEFAULT_AGENT = "auto"
#: the Pc methods of :data:`spacenav.collision.PC_METHODS`, in registration order
PC_METHOD_NAMES = ("foster", "elrod", "chan", "chen-bai", "max", "monte-carlo", "nc3d")
#: the propagators of :data:`spacenav.propagation.PROPAGATORS`, in registration order
PROPAGATOR_NAMES = ("kepler", "sgp4", "numerical")
