"""Physical constants, unit conversions and the names of the element deviations: the bottom
module, imported by everything, importing nothing.

Values are SI. Sources: docs/design.md (units; mu), EGM2008 (J2 and the equatorial radius of the
gravity model: Pavlis et al. 2012, J. Geophys. Res. 117, B04406; J2 = -sqrt(5) C20 with the
normalized C20 = -4.84165143790815e-4).
"""

MU_EARTH = 3.986004418e14  #: m^3/s^2, EGM2008/WGS-84 gravitational parameter
EARTH_EQUATORIAL_RADIUS_M = 6378137.0  #: m, WGS-84's semi-major axis (EGM2008's reference radius is 6378136.3 m)
J2_EGM2008 = 1.0826266835531513e-3  #: Earth's second zonal harmonic (unnormalized), EGM2008
SECONDS_PER_DAY = 86400.0  #: s in a day (MJD2000 epochs are days)
EARTH_ROTATION_RATE_RAD_S = 7.292115e-5  #: rad/s, WGS-84 (the atmosphere turns with the Earth)
EARTH_FLATTENING = 1.0 / 298.257223563  #: WGS-84 (geodetic altitude for the density)
DENSITY_MODELS = ("exponential", "nrlmsise00", "none")  #: the numerical propagator's atmospheres (density_model)
MAX_GRAVITY_DEGREE = 20  #: highest degree of the numerical propagator's zonal field (ModelSettings.gravity_degree)

#: Orbital elements whose deviations from the unmaneuvered orbit the engine reports and the reward
#: may limit (a in m, the angles in rad; spacenav.core.kepler).
ELEMENT_NAMES = ("a", "e", "i", "raan", "argp", "mean_anomaly")
#: Deviations in non-singular elements beside them: the change of the eccentricity vector and of
#: the mean argument of latitude (rad) (spacenav.core.kepler.nonsingular_deviations).
NONSINGULAR_NAMES = ("e_vector", "arg_latitude")
