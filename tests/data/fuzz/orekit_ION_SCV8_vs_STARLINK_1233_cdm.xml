<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <COMMENT>=CDM_ID:519959713</COMMENT>
    <COMMENT>MEETS EMERGENCY CRITERIA</COMMENT>
    <CREATION_DATE>2023-07-05T14:13:59.000000</CREATION_DATE>
    <ORIGINATOR>CSpOC</ORIGINATOR>
    <MESSAGE_FOR>ION SCV-008</MESSAGE_FOR>
    <MESSAGE_ID>000055051_conj_000045214_2023186203115_18614093864417</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <COMMENT>Screening Option = Covariance</COMMENT>
      <TCA>2023-07-05T20:31:15.893</TCA>
      <MISS_DISTANCE units="m">55</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">14544</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">-21.3</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">-15.2</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">-49.3</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">1.9</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">-13954.8</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">4100.4</RELATIVE_VELOCITY_N>
      </relativeStateVector>
      <COLLISION_PROBABILITY>0.004450713</COLLISION_PROBABILITY>
      <COLLISION_PROBABILITY_METHOD>FOSTER-1992</COLLISION_PROBABILITY_METHOD>
    </relativeMetadataData>
    <segment>
      <metadata>
        <COMMENT>Covariance Scale Factor = 1.000000</COMMENT>
        <COMMENT>Exclusion Volume Radius = 5.000000 [m]</COMMENT>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>55051</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>ION SCV-008</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>2023-001AU</INTERNATIONAL_DESIGNATOR>
        <OBJECT_TYPE>PAYLOAD</OBJECT_TYPE>
        <OPERATOR_CONTACT_POSITION>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~55051/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_CONTACT_POSITION>
        <OPERATOR_ORGANIZATION>D-Orbit</OPERATOR_ORGANIZATION>
        <OPERATOR_PHONE>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~55051/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_PHONE>
        <OPERATOR_EMAIL>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~55051/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_EMAIL>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>N/A</MANEUVERABLE>
        <REF_FRAME>ITRF</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude = 552   [km]</COMMENT>
        <COMMENT>Perigee Altitude = 518   [km]</COMMENT>
        <COMMENT>Inclination = 98.2  [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 1.950814590000000E-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -9.688012210957092E+00 4.155828327654824E+02  1.733266162619454E-01  [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -4.587706552343564E-01 4.604587822035064E-03  2.279082990530939E-05  [m/sec]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2023-07-04T14:13:59.004000</TIME_LASTOB_START>
          <TIME_LASTOB_END>2023-07-05T14:13:59.004000</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">4.04</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">4.04</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>171</OBS_AVAILABLE>
          <OBS_USED>171</OBS_USED>
          <RESIDUALS_ACCEPTED units="%">99.7</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>0.97</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">1.2007</AREA_PC>
          <CD_AREA_OVER_MASS units="m**2/kg">0.012382264312</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.020928522633</CR_AREA_OVER_MASS>
          <THRUST_ACCELERATION units="m/s**2">0</THRUST_ACCELERATION>
          <SEDR units="W/kg">0.000710568</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-5719.153201</X>
          <Y units="km">-2486.155271</Y>
          <Z units="km">-3021.252701</Z>
          <X_DOT units="km/s">2.333174842</X_DOT>
          <Y_DOT units="km/s">2.825732323</Y_DOT>
          <Z_DOT units="km/s">-6.727808538</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">127.5401258877026</CR_R>
          <CT_R units="m**2">-216.5469301895778</CT_R>
          <CT_T units="m**2">9738.762752029239</CT_T>
          <CN_R units="m**2">23.41184551274494</CN_R>
          <CN_T units="m**2">-5.346171445289681</CN_T>
          <CN_N units="m**2">24.60870138594973</CN_N>
          <CRDOT_R units="m**2/s">0.2482739312599897</CRDOT_R>
          <CRDOT_T units="m**2/s">-10.55496325674788</CRDOT_T>
          <CRDOT_N units="m**2/s">0.005950144116086071</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.01147849769311488</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.1375882369099475</CTDOT_R>
          <CTDOT_T units="m**2/s">0.1222189661319367</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.02576925085939057</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.0001458466399925159</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.0001499094267380701</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.008141795305978281</CNDOT_R>
          <CNDOT_T units="m**2/s">-0.05578838789977865</CNDOT_T>
          <CNDOT_N units="m**2/s">-0.0003344474012710994</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">0.00005801069817622688</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.000008757429553163563</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.00009287778622823746</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">0</CDRG_R>
          <CDRG_T units="m**3/kg">0</CDRG_T>
          <CDRG_N units="m**3/kg">0</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">0</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0</CDRG_DRG>
          <CSRP_R units="m**3/kg">0</CSRP_R>
          <CSRP_T units="m**3/kg">0</CSRP_T>
          <CSRP_N units="m**3/kg">0</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">0</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">0</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <COMMENT>Covariance Scale Factor = 1.000000</COMMENT>
        <COMMENT>Exclusion Volume Radius = 5.000000 [m]</COMMENT>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>45214</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>STARLINK-1233</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>2020-012AN</INTERNATIONAL_DESIGNATOR>
        <OBJECT_TYPE>PAYLOAD</OBJECT_TYPE>
        <OPERATOR_CONTACT_POSITION>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~45214/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_CONTACT_POSITION>
        <OPERATOR_ORGANIZATION>SpaceX</OPERATOR_ORGANIZATION>
        <OPERATOR_PHONE>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~45214/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_PHONE>
        <OPERATOR_EMAIL>https://www.space-track.org/expandedspacedata/query/class/organization/object/~~45214/orderby/ORG_NAME,INFO_ID/format/html/emptyresult/show/</OPERATOR_EMAIL>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>ITRF</REF_FRAME>
        <GRAVITY_MODEL>EGM-96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>NO</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude = 567   [km]</COMMENT>
        <COMMENT>Perigee Altitude = 558   [km]</COMMENT>
        <COMMENT>Inclination = 53.1  [deg]</COMMENT>
        <COMMENT>DCP Density Forecast Uncertainty = 2.011436850000000E-01</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Pos = -6.038806418899802E+01 3.295512353006206E+03  3.089301620143486E+00  [m]</COMMENT>
        <COMMENT>DCP Sensitivity Vector RTN Vel = -3.579393653874041E+00 3.164157654838632E-02  3.607008102839470E-03  [m/sec]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2023-07-04T14:13:59.196000</TIME_LASTOB_START>
          <TIME_LASTOB_END>2023-07-05T14:13:59.196000</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">2.5</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">2.2</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>742</OBS_AVAILABLE>
          <OBS_USED>62</OBS_USED>
          <RESIDUALS_ACCEPTED units="%">100</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.429</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">1.8385</AREA_PC>
          <CD_AREA_OVER_MASS units="m**2/kg">0.086712881656</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0</CR_AREA_OVER_MASS>
          <THRUST_ACCELERATION units="m/s**2">0.000000000001</THRUST_ACCELERATION>
          <SEDR units="W/kg">0.0046243</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-5719.163147</X>
          <Y units="km">-2486.1092</Y>
          <Z units="km">-3021.22287</Z>
          <X_DOT units="km/s">-0.41596327</X_DOT>
          <Y_DOT units="km/s">-5.20688041</Y_DOT>
          <Z_DOT units="km/s">5.081948896</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">964.6447977021088</CR_R>
          <CT_R units="m**2">-29096.52093664356</CT_R>
          <CT_T units="m**2">1555885.738355947</CT_T>
          <CN_R units="m**2">-610.4622634358643</CN_R>
          <CN_T units="m**2">7105.637820746857</CN_T>
          <CN_N units="m**2">1325.505208766663</CN_N>
          <CRDOT_R units="m**2/s">31.55505053547703</CRDOT_R>
          <CRDOT_T units="m**2/s">-1687.047343882137</CRDOT_T>
          <CRDOT_N units="m**2/s">-7.503566951636299</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">1.829454352163062</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.7822616662183071</CTDOT_R>
          <CTDOT_T units="m**2/s">16.88006830847172</CTDOT_T>
          <CTDOT_N units="m**2/s">0.627700053500938</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.01829894383644205</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.000706074549697974</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.004835998593925756</CNDOT_R>
          <CNDOT_T units="m**2/s">-0.1102870161755583</CNDOT_T>
          <CNDOT_N units="m**2/s">-0.2277988353274012</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">0.00005700360443949522</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.00001234324761245689</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.0003799085974184537</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">0</CDRG_R>
          <CDRG_T units="m**3/kg">0</CDRG_T>
          <CDRG_N units="m**3/kg">0</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">0</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0</CDRG_DRG>
          <CSRP_R units="m**3/kg">0</CSRP_R>
          <CSRP_T units="m**3/kg">0</CSRP_T>
          <CSRP_N units="m**3/kg">0</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">0</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">0</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">0</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
