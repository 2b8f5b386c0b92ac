<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <COMMENT>SCREENING_OPTION = Covariance</COMMENT>
    <CREATION_DATE>2022-12-06T00:32:34.000</CREATION_DATE>
    <ORIGINATOR>CARA</ORIGINATOR>
    <MESSAGE_FOR>WORLDVIEW 2</MESSAGE_FOR>
    <MESSAGE_ID>000035946_conj_000030648_20221210_140311_20221206_003234</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <COMMENT>SCREENING_OPTION = Covariance</COMMENT>
      <COMMENT>HBR = 20 [m]</COMMENT>
      <TCA>2022-12-10T14:03:11.516</TCA>
      <MISS_DISTANCE units="m">7243</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">54</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">478.3</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">6885</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">2198.7</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">-17.6</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">16.5</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">-47.8</RELATIVE_VELOCITY_N>
      </relativeStateVector>
      <COLLISION_PROBABILITY>0.00000000000000000000004455</COLLISION_PROBABILITY>
      <COLLISION_PROBABILITY_METHOD>FOSTER-1992</COLLISION_PROBABILITY_METHOD>
    </relativeMetadataData>
    <segment>
      <metadata>
        <COMMENT>COVARIANCE_SCALE_FACTOR = 1.000</COMMENT>
        <COMMENT>EXCLUSION_VOLUME_RADIUS = 5 [m]</COMMENT>
        <COMMENT>OD_DATA_SOURCE = ASW</COMMENT>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>000035946</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>WORLDVIEW 2</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>2009-055A</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>N/A</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude = 772 [km]</COMMENT>
        <COMMENT>Perigee Altitude = 759 [km]</COMMENT>
        <COMMENT>Inclination = 98.5 [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 1.812080689999999994e-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -3.426616718692891084e+00 1.910319494594873959e+03 1.701699713252000090e-01 [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -1.996275255025913964e+00 4.842462082400000520e-03 1.105774699599999800e-03 [m/sec]</COMMENT>
        <odParameters>
          <RECOMMENDED_OD_SPAN units="d">3.48</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">3.48</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>560</OBS_AVAILABLE>
          <OBS_USED>559</OBS_USED>
          <TRACKS_AVAILABLE>185</TRACKS_AVAILABLE>
          <TRACKS_USED>185</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">99.1</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.178</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <CD_AREA_OVER_MASS units="m**2/kg">0.022378</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.00927</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.000062</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-1399.301973324102</X>
          <Y units="km">-3794.3412044674405</Y>
          <Z units="km">5881.82938432926</Z>
          <X_DOT units="km/s">-3.902908232482887</X_DOT>
          <Y_DOT units="km/s">-4.8961476501028045</Y_DOT>
          <Z_DOT units="km/s">-4.078608088257972</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">73.12783066816509</CR_R>
          <CT_R units="m**2">-267.6079322859743</CT_R>
          <CT_T units="m**2">152459.5366746183</CT_T>
          <CN_R units="m**2">10.596054468625821</CN_R>
          <CN_T units="m**2">3.913829996957119</CN_T>
          <CN_N units="m**2">9.288796342281287</CN_N>
          <CRDOT_R units="m**2/s">0.2552078029477456</CRDOT_R>
          <CRDOT_T units="m**2/s">-159.2969526422487</CRDOT_T>
          <CRDOT_N units="m**2/s">-0.007767822998697624</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.16645803610031068</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.07670887452104794</CTDOT_R>
          <CTDOT_T units="m**2/s">0.3859306911000532</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.0110867217510582</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.0003777000692769</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.000080540685182</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.0005650536667205</CNDOT_R>
          <CNDOT_T units="m**2/s">0.1019069962148583</CNDOT_T>
          <CNDOT_N units="m**2/s">0.005665158028923042</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.0001079173600793</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.0000005158589413</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.0000073478351463</CNDOT_NDOT>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <COMMENT>COVARIANCE_SCALE_FACTOR = 1.000</COMMENT>
        <COMMENT>EXCLUSION_VOLUME_RADIUS = 1 [m]</COMMENT>
        <COMMENT>OD_DATA_SOURCE = ASW</COMMENT>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>000030648</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>FENGYUN 1C DEB</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1999-025APF</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>N/A</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude = 837 [km]</COMMENT>
        <COMMENT>Perigee Altitude = 773 [km]</COMMENT>
        <COMMENT>Inclination = 98.7 [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 1.814219290000000095e-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -8.160872461042951898e+01 2.874698679796134093e+04 2.598515261415310196e+00 [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -2.996756362259366924e+01 6.278685033509999458e-02 1.694218430129999786e-02 [m/sec]</COMMENT>
        <odParameters>
          <RECOMMENDED_OD_SPAN units="d">5.34</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">5.34</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>87</OBS_AVAILABLE>
          <OBS_USED>86</OBS_USED>
          <TRACKS_AVAILABLE>22</TRACKS_AVAILABLE>
          <TRACKS_USED>22</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">100</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.603</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <CD_AREA_OVER_MASS units="m**2/kg">0.403329</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.177647</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.000901</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-1401.1654745051703</X>
          <Y units="km">-3800.284712562003</Y>
          <Z units="km">5878.1323119052295</Z>
          <X_DOT units="km/s">-3.94776296475352</X_DOT>
          <Y_DOT units="km/s">-4.8718664145934385</Y_DOT>
          <Z_DOT units="km/s">-4.095034446794666</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">1276.406594760882</CR_R>
          <CT_R units="m**2">-74822.66303368511</CT_R>
          <CT_T units="m**2">28489299.66875822</CT_T>
          <CN_R units="m**2">171.15780289729298</CN_R>
          <CN_T units="m**2">3319.08365043812</CN_T>
          <CN_N units="m**2">765.41361939146</CN_N>
          <CRDOT_R units="m**2/s">77.44727238215354</CRDOT_R>
          <CRDOT_T units="m**2/s">-29701.96120167225</CRDOT_T>
          <CRDOT_N units="m**2/s">-3.671751862948423</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">30.966772597096067</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-1.27163630913108</CTDOT_R>
          <CTDOT_T units="m**2/s">56.27427721789005</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.18043340169142053</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.058086535612087</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.001280870222336698</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.1017825546392761</CNDOT_R>
          <CNDOT_T units="m**2/s">16.993537434110692</CNDOT_T>
          <CNDOT_N units="m**2/s">0.3557073735122553</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.01781433052093007</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.0001189345322196</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.0003410194421683</CNDOT_NDOT>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
