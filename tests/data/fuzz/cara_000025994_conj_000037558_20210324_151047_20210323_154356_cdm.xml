<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <COMMENT>SCREENING_OPTION = Covariance</COMMENT>
    <CREATION_DATE>2021-03-23T15:43:56.000</CREATION_DATE>
    <ORIGINATOR>CARA</ORIGINATOR>
    <MESSAGE_FOR>TERRA</MESSAGE_FOR>
    <MESSAGE_ID>000025994_conj_000037558_20210324_151047_20210323_154356</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <COMMENT>SCREENING_OPTION = Covariance</COMMENT>
      <COMMENT>HBR = 15 [m]</COMMENT>
      <TCA>2021-03-24T15:10:47.417</TCA>
      <MISS_DISTANCE units="m">108</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">11073</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">-5.5</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">73.7</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">-78.2</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">52.5</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">-8157</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">-7488.6</RELATIVE_VELOCITY_N>
      </relativeStateVector>
      <COLLISION_PROBABILITY>0.02117</COLLISION_PROBABILITY>
      <COLLISION_PROBABILITY_METHOD>FOSTER-1992</COLLISION_PROBABILITY_METHOD>
    </relativeMetadataData>
    <segment>
      <metadata>
        <COMMENT>COVARIANCE_SCALE_FACTOR = 1.000</COMMENT>
        <COMMENT>EXCLUSION_VOLUME_RADIUS = 19 [m]</COMMENT>
        <COMMENT>OD_DATA_SOURCE = ASW</COMMENT>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>000025994</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>TERRA</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1999-068A</INTERNATIONAL_DESIGNATOR>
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
        <COMMENT>Apogee Altitude = 714 [km]</COMMENT>
        <COMMENT>Perigee Altitude = 706 [km]</COMMENT>
        <COMMENT>Inclination = 98.2 [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 2.403870929999999961e-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -9.080635050587999579e-01 7.074814699306718069e+01 -1.712729693630000299e-02 [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -7.482966730750000017e-02 4.436760323999999994e-04 4.480347790000000044e-05 [m/sec]</COMMENT>
        <odParameters>
          <RECOMMENDED_OD_SPAN units="d">3.77</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">3.77</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>461</OBS_AVAILABLE>
          <OBS_USED>458</OBS_USED>
          <TRACKS_AVAILABLE>149</TRACKS_AVAILABLE>
          <TRACKS_USED>148</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">98.7</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.322</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <CD_AREA_OVER_MASS units="m**2/kg">0.023827</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.015946</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.000041</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">31.469755321311194</X>
          <Y units="km">1068.5296151305026</Y>
          <Z units="km">6991.045229035729</Z>
          <X_DOT units="km/s">7.032447307172805</X_DOT>
          <Y_DOT units="km/s">-2.5968208038883027</Y_DOT>
          <Z_DOT units="km/s">0.36433320599159236</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">12.65652366685803</CR_R>
          <CT_R units="m**2">-25.84549971465441</CT_R>
          <CT_T units="m**2">569.5035048456583</CT_T>
          <CN_R units="m**2">0.8830841353112673</CN_R>
          <CN_T units="m**2">-0.8011494203009112</CN_T>
          <CN_N units="m**2">2.473298153229269</CN_N>
          <CRDOT_R units="m**2/s">0.02587969671701851</CRDOT_R>
          <CRDOT_T units="m**2/s">-0.5947663457917843</CRDOT_T>
          <CRDOT_N units="m**2/s">0.001624017164971764</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.0006329568632729</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.0133112585085214</CTDOT_R>
          <CTDOT_T units="m**2/s">0.02438571697725185</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.0009304374299378</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.0000242625281875</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.0000140175783437</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.001163449350681986</CNDOT_R>
          <CNDOT_T units="m**2/s">-0.0007308233145685</CNDOT_T>
          <CNDOT_N units="m**2/s">0.000628887037488</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">0.0000009241436601</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.0000012327212466</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.000011586602942</CNDOT_NDOT>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <COMMENT>COVARIANCE_SCALE_FACTOR = 1.000</COMMENT>
        <COMMENT>EXCLUSION_VOLUME_RADIUS = 1 [m]</COMMENT>
        <COMMENT>OD_DATA_SOURCE = ASW</COMMENT>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>000037558</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>IRIDIUM 33 DEB</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1997-051XT</INTERNATIONAL_DESIGNATOR>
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
        <COMMENT>Apogee Altitude = 766 [km]</COMMENT>
        <COMMENT>Perigee Altitude = 661 [km]</COMMENT>
        <COMMENT>Inclination = 86.4 [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 2.462314389999999964e-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -5.500481862255223398e+00 8.862075170591625692e+02 -2.456990700759000001e-01 [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -9.427256003712000121e-01 5.040680330399999534e-03 -3.130227452000000003e-04 [m/sec]</COMMENT>
        <odParameters>
          <RECOMMENDED_OD_SPAN units="d">17.35</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">17.35</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>34</OBS_AVAILABLE>
          <OBS_USED>32</OBS_USED>
          <TRACKS_AVAILABLE>12</TRACKS_AVAILABLE>
          <TRACKS_USED>11</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">96.2</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.931</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <CD_AREA_OVER_MASS units="m**2/kg">0.311685</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.105501</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.000456</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">31.511451274463653</X>
          <Y units="km">1068.4309214311281</Y>
          <Z units="km">6991.054608003072</Z>
          <X_DOT units="km/s">-3.226409210902199</X_DOT>
          <Y_DOT units="km/s">-6.701258014016576</Y_DOT>
          <Z_DOT units="km/s">1.09095682992358</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">594.163353469671</CR_R>
          <CT_R units="m**2">1106.746194512233</CT_R>
          <CT_T units="m**2">55221.40915825495</CT_T>
          <CN_R units="m**2">-89.15122944449601</CN_R>
          <CN_T units="m**2">-314.8303786510657</CN_T>
          <CN_N units="m**2">176.638370961969</CN_N>
          <CRDOT_R units="m**2/s">-1.284331246116124</CRDOT_R>
          <CRDOT_T units="m**2/s">-58.31429531381794</CRDOT_T>
          <CRDOT_N units="m**2/s">0.23763605939796642</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.06188489680067621</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.6196019137522885</CTDOT_R>
          <CTDOT_T units="m**2/s">-1.176562832269137</CTDOT_T>
          <CTDOT_N units="m**2/s">0.09265376254500947</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">0.001365513664943556</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.0006462195067915</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">-0.14968262361677678</CNDOT_R>
          <CNDOT_T units="m**2/s">0.23000602705242068</CNDOT_T>
          <CNDOT_N units="m**2/s">0.3658582707589077</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.0002456675725298</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">0.0001580010547687</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.001228024334903376</CNDOT_NDOT>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
