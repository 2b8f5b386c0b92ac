"""Physical constants and unit conversions: the bottom module, imported by everything, importing nothing.

Values are SI. Sources: DESIGN.md section 2 (mu), EGM2008 (J2 and the equatorial radius of the
gravity model: Pavlis et al. 2012, J. Geophys. Res. 117, B04406; J2 = -sqrt(5) C20 with the
normalized C20 = -4.84165143790815e-4).
"""

MU_EARTH = 3.986004418e14  #: m^3/s^2, EGM2008/WGS-84 gravitational parameter
EARTH_EQUATORIAL_RADIUS_M = 6378137.0  #: m, reference radius of EGM2008 (and WGS-84's semi-major axis)
J2_EGM2008 = 1.0826266835531513e-3  #: Earth's second zonal harmonic (unnormalized), EGM2008
SECONDS_PER_DAY = 86400.0
