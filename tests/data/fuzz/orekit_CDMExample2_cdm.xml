<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <COMMENT>Relative Metadata/Data</COMMENT>
    <CREATION_DATE>2010-03-12T22:31:12.000</CREATION_DATE>
    <ORIGINATOR>JSPOC</ORIGINATOR>
    <MESSAGE_FOR>SATELLITE A</MESSAGE_FOR>
    <MESSAGE_ID>201113719185</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <COMMENT>Relative Metadata/Data</COMMENT>
      <COMMENT>Object1 Metadata</COMMENT>
      <TCA>2010-03-13T22:37:52.618</TCA>
      <MISS_DISTANCE units="m">715</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">14762</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">27.4</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">-70.2</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">711.8</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">-7.2</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">-14692</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">-1437.2</RELATIVE_VELOCITY_N>
      </relativeStateVector>
      <START_SCREEN_PERIOD>2010-03-12T18:29:32.212</START_SCREEN_PERIOD>
      <STOP_SCREEN_PERIOD>2010-03-15T18:29:32.212</STOP_SCREEN_PERIOD>
      <SCREEN_VOLUME_FRAME>RTN</SCREEN_VOLUME_FRAME>
      <SCREEN_VOLUME_SHAPE>ELLIPSOID</SCREEN_VOLUME_SHAPE>
      <SCREEN_VOLUME_X units="m">200</SCREEN_VOLUME_X>
      <SCREEN_VOLUME_Y units="m">1000</SCREEN_VOLUME_Y>
      <SCREEN_VOLUME_Z units="m">1000</SCREEN_VOLUME_Z>
      <SCREEN_ENTRY_TIME>2010-03-13T22:37:52.222</SCREEN_ENTRY_TIME>
      <SCREEN_EXIT_TIME>2010-03-13T22:37:52.824</SCREEN_EXIT_TIME>
      <COLLISION_PROBABILITY>0.00004835</COLLISION_PROBABILITY>
      <COLLISION_PROBABILITY_METHOD>FOSTER-1992</COLLISION_PROBABILITY_METHOD>
    </relativeMetadataData>
    <segment>
      <metadata>
        <COMMENT>Object1 Data</COMMENT>
        <COMMENT>Object1 OD Parameters</COMMENT>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>12345</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>SATELLITE A</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1997-030E</INTERNATIONAL_DESIGNATOR>
        <OBJECT_TYPE>PAYLOAD</OBJECT_TYPE>
        <OPERATOR_CONTACT_POSITION>OSA</OPERATOR_CONTACT_POSITION>
        <OPERATOR_ORGANIZATION>EUMETSAT</OPERATOR_ORGANIZATION>
        <OPERATOR_PHONE>+49615130312</OPERATOR_PHONE>
        <OPERATOR_EMAIL>JOHN.DOE@SOMEWHERE.NET</OPERATOR_EMAIL>
        <EPHEMERIS_NAME>EPHEMERIS SATELLITE A</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <ORBIT_CENTER>EARTH</ORBIT_CENTER>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JACCHIA 70 DCA</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON, SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>NO</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>NO</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Object1 Additional Parameters</COMMENT>
        <COMMENT>Apogee Altitude=779 km</COMMENT>
        <COMMENT>Perigee Altitude=765 km</COMMENT>
        <COMMENT>Inclination=86.4 deg</COMMENT>
        <COMMENT>Object1 State Vector</COMMENT>
        <COMMENT>Object1 Covariance in the RTN Coordinate Frame</COMMENT>
        <COMMENT>Object2 Metadata</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2010-03-12T02:14:12.746</TIME_LASTOB_START>
          <TIME_LASTOB_END>2010-03-12T02:14:12.746</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">7.88</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">5.5</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>592</OBS_AVAILABLE>
          <OBS_USED>579</OBS_USED>
          <TRACKS_AVAILABLE>123</TRACKS_AVAILABLE>
          <TRACKS_USED>119</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">97.8</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>0.864</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">5.2</AREA_PC>
          <MASS units="kg">251.6</MASS>
          <CD_AREA_OVER_MASS units="m**2/kg">0.045663</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0</CR_AREA_OVER_MASS>
          <THRUST_ACCELERATION units="m/s**2">0</THRUST_ACCELERATION>
          <SEDR units="W/kg">0.000045457</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">2570.097065</X>
          <Y units="km">2244.654904</Y>
          <Z units="km">6281.497978</Z>
          <X_DOT units="km/s">4.418769571</X_DOT>
          <Y_DOT units="km/s">4.833547743</Y_DOT>
          <Z_DOT units="km/s">-3.526774282</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">41.42</CR_R>
          <CT_R units="m**2">-8.579</CT_R>
          <CT_T units="m**2">2533</CT_T>
          <CN_R units="m**2">-23.13</CN_R>
          <CN_T units="m**2">13.36</CN_T>
          <CN_N units="m**2">70.98</CN_N>
          <CRDOT_R units="m**2/s">0.00252</CRDOT_R>
          <CRDOT_T units="m**2/s">-5.476</CRDOT_T>
          <CRDOT_N units="m**2/s">0.0008626</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.005744</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.01006</CTDOT_R>
          <CTDOT_T units="m**2/s">0.004041</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.001359</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.00001502</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.00001049</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.001053</CNDOT_R>
          <CNDOT_T units="m**2/s">-0.003412</CNDOT_T>
          <CNDOT_N units="m**2/s">0.01213</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.000003004</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.000001091</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.00005529</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">-1.862</CDRG_R>
          <CDRG_T units="m**3/kg">3.53</CDRG_T>
          <CDRG_N units="m**3/kg">-0.31</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">-0.0001214</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0.000258</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">-0.00006467</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.000003483</CDRG_DRG>
          <CSRP_R units="m**3/kg">-149.2</CSRP_R>
          <CSRP_T units="m**3/kg">204.4</CSRP_T>
          <CSRP_N units="m**3/kg">-23.31</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">-0.001254</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0.02013</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">-0.0047</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0.000221</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.01593</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <COMMENT>Object2 Data</COMMENT>
        <COMMENT>Object2 OD Parameters</COMMENT>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>30337</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>FENGYUN 1C DEB</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1999-025AA</INTERNATIONAL_DESIGNATOR>
        <OBJECT_TYPE>DEBRIS</OBJECT_TYPE>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>NO</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JACCHIA 70 DCA</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON, SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>NO</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Object2 Additional Parameters</COMMENT>
        <COMMENT>Apogee Altitude=786 km</COMMENT>
        <COMMENT>Perigee Altitude=414 km</COMMENT>
        <COMMENT>Inclination=98.9 deg</COMMENT>
        <COMMENT>Object2 State Vector</COMMENT>
        <COMMENT>Object2 Covariance in the RTN Coordinate Frame</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2010-03-12T01:14:12.746</TIME_LASTOB_START>
          <TIME_LASTOB_END>2010-03-12T03:14:12.746</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">2.63</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">2.63</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>59</OBS_AVAILABLE>
          <OBS_USED>58</OBS_USED>
          <TRACKS_AVAILABLE>15</TRACKS_AVAILABLE>
          <TRACKS_USED>15</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">97.8</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>0.864</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">0.9</AREA_PC>
          <CD_AREA_OVER_MASS units="m**2/kg">0.118668</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.075204</CR_AREA_OVER_MASS>
          <THRUST_ACCELERATION units="m/s**2">0</THRUST_ACCELERATION>
          <SEDR units="W/kg">0.005409</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">2569.5408</X>
          <Y units="km">2245.093614</Y>
          <Z units="km">6281.599946</Z>
          <X_DOT units="km/s">-2.8886125</X_DOT>
          <Y_DOT units="km/s">-6.007247516</Y_DOT>
          <Z_DOT units="km/s">3.328770172</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">1337</CR_R>
          <CT_R units="m**2">-48060</CT_R>
          <CT_T units="m**2">2492000</CT_T>
          <CN_R units="m**2">-32.98</CN_R>
          <CN_T units="m**2">-758.88</CN_T>
          <CN_N units="m**2">71.05</CN_N>
          <CRDOT_R units="m**2/s">0.002591</CRDOT_R>
          <CRDOT_T units="m**2/s">-0.04152</CRDOT_T>
          <CRDOT_N units="m**2/s">-0.000001784</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.00006886</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.01016</CTDOT_R>
          <CTDOT_T units="m**2/s">-0.0001506</CTDOT_T>
          <CTDOT_N units="m**2/s">0.001637</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.000002987</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.00001059</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.0044</CNDOT_R>
          <CNDOT_T units="m**2/s">0.008482</CNDOT_T>
          <CNDOT_N units="m**2/s">0.00008633</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.000001903</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.000004594</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.00005178</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">-0.5117</CDRG_R>
          <CDRG_T units="m**3/kg">1.319</CDRG_T>
          <CDRG_N units="m**3/kg">-0.09034</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">-0.00007708</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0.00007402</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">-0.00001903</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.000001053</CDRG_DRG>
          <CSRP_R units="m**3/kg">-32.97</CSRP_R>
          <CSRP_T units="m**3/kg">81.64</CSRP_T>
          <CSRP_N units="m**3/kg">-5.651</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">-0.004636</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0.004738</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">-0.001198</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0.00006407</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.004108</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
