<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <CREATION_DATE>2000-01-01T00:00:00.000</CREATION_DATE>
    <ORIGINATOR>JSPOC</ORIGINATOR>
    <MESSAGE_ID>A09_case_01</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <COMMENT>HBR                        = 15.0</COMMENT>
      <TCA>2000-01-01T00:00:00.000</TCA>
      <MISS_DISTANCE units="m">5.049717</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">0.014142377</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">-0.502165</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">-0.497806</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">4.999966</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">-0.009963</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">0.010037</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">-0.000001</RELATIVE_VELOCITY_N>
      </relativeStateVector>
    </relativeMetadataData>
    <segment>
      <metadata>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>1001</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>1001</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1001</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude            = NaN   [km]</COMMENT>
        <COMMENT>Perigee Altitude           = NaN   [km]</COMMENT>
        <COMMENT>Inclination                = NaN   [deg]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2000-01-01T00:00:00.000</TIME_LASTOB_START>
          <TIME_LASTOB_END>2000-01-01T00:00:00.000</TIME_LASTOB_END>
        </odParameters>
        <stateVector>
          <X units="km">153.446765</X>
          <Y units="km">41874.15587</Y>
          <Z units="km">0</Z>
          <X_DOT units="km/s">3.066874761</X_DOT>
          <Y_DOT units="km/s">-0.011373615</Y_DOT>
          <Z_DOT units="km/s">0</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">19.88970273925819</CR_R>
          <CT_R units="m**2">-352.4140813027809</CT_R>
          <CT_T units="m**2">6496.749385722737</CT_T>
          <CN_R units="m**2">0</CN_R>
          <CN_T units="m**2">0</CN_T>
          <CN_N units="m**2">1.2050395223076</CN_N>
          <CRDOT_R units="m**2/s">0.02675448519614438</CRDOT_R>
          <CRDOT_T units="m**2/s">-0.4943011253984911</CRDOT_T>
          <CRDOT_N units="m**2/s">0</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.0000376135871414707</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.001027762112958557</CTDOT_R>
          <CTDOT_T units="m**2/s">0.01780445954821163</CTDOT_T>
          <CTDOT_N units="m**2/s">0</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.00000134990561145149</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.00000005376164545080801</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0</CNDOT_R>
          <CNDOT_T units="m**2/s">0</CNDOT_T>
          <CNDOT_N units="m**2/s">-0.000060708763444925</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">0</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">0</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.0000000033903900107678</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">0</CDRG_R>
          <CDRG_T units="m**3/kg">0</CDRG_T>
          <CDRG_N units="m**3/kg">0</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">0</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.000000000001</CDRG_DRG>
          <CSRP_R units="m**3/kg">0</CSRP_R>
          <CSRP_T units="m**3/kg">0</CSRP_T>
          <CSRP_N units="m**3/kg">0</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">0</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">0</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.000000000001</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>1002</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>1002</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1002</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude            = NaN   [km]</COMMENT>
        <COMMENT>Perigee Altitude           = NaN   [km]</COMMENT>
        <COMMENT>Inclination                = NaN   [deg]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2000-01-01T00:00:00.000</TIME_LASTOB_START>
          <TIME_LASTOB_END>2000-01-01T00:00:00.000</TIME_LASTOB_END>
        </odParameters>
        <stateVector>
          <X units="km">153.447264</X>
          <Y units="km">41874.15637</Y>
          <Z units="km">0.005</Z>
          <X_DOT units="km/s">3.066864761</X_DOT>
          <Y_DOT units="km/s">-0.011363615</Y_DOT>
          <Z_DOT units="km/s">-0.000000001</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">19.89074842319444</CR_R>
          <CT_R units="m**2">-352.4310089952797</CT_R>
          <CT_T units="m**2">6496.894829253188</CT_T>
          <CN_R units="m**2">-0.000000000000000000009767348673026151</CN_R>
          <CN_T units="m**2">0.0000000000000000006463165376425425</CN_T>
          <CN_N units="m**2">1.204674647143796</CN_N>
          <CRDOT_R units="m**2/s">0.0267557387245293</CRDOT_R>
          <CRDOT_T units="m**2/s">-0.4943115446971844</CRDOT_T>
          <CRDOT_N units="m**2/s">-0.000000000000000000000105465528100511</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.00003761433292802947</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.001027907518900499</CTDOT_R>
          <CTDOT_T units="m**2/s">0.01780719276302711</CTDOT_T>
          <CTDOT_N units="m**2/s">0.000000000000000000000002016252743098005</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.0000013501117233134</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.00000005377343757879955</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">-0.00000000000000000000006046657966019954</CNDOT_R>
          <CNDOT_T units="m**2/s">0.0000000000000000000006318580118652501</CNDOT_T>
          <CNDOT_N units="m**2/s">-0.00006071534561359923</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.000000000000000000000000008386681333817634</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">0.000000000000000000000000002258381275085438</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.00000000339208034523443</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">0</CDRG_R>
          <CDRG_T units="m**3/kg">0</CDRG_T>
          <CDRG_N units="m**3/kg">0</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">0</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.000000000001</CDRG_DRG>
          <CSRP_R units="m**3/kg">0</CSRP_R>
          <CSRP_T units="m**3/kg">0</CSRP_T>
          <CSRP_N units="m**3/kg">0</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">0</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">0</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.000000000001</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
