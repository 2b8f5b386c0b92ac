<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <CREATION_DATE>2017-225T22:16:40.000</CREATION_DATE>
    <ORIGINATOR>JSPOC</ORIGINATOR>
    <MESSAGE_ID>29499_conj_31746_20170820_050235_20170813_221640</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <TCA>2017-232T05:02:35.819</TCA>
      <MISS_DISTANCE units="m">7306.054688</MISS_DISTANCE>
      <RELATIVE_SPEED units="m/s">66.803100586</RELATIVE_SPEED>
      <relativeStateVector>
        <RELATIVE_POSITION_R units="m">-59.946598</RELATIVE_POSITION_R>
        <RELATIVE_POSITION_T units="m">7056.211426</RELATIVE_POSITION_T>
        <RELATIVE_POSITION_N units="m">1893.336914</RELATIVE_POSITION_N>
        <RELATIVE_VELOCITY_R units="m/s">-11.904530525</RELATIVE_VELOCITY_R>
        <RELATIVE_VELOCITY_T units="m/s">-17.129621506</RELATIVE_VELOCITY_T>
        <RELATIVE_VELOCITY_N units="m/s">63.462680817</RELATIVE_VELOCITY_N>
      </relativeStateVector>
    </relativeMetadataData>
    <segment>
      <metadata>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>29499</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>METOP-A</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>NONE</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM_96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude= 832.4692   [km]</COMMENT>
        <COMMENT>Perigee Altitude= 825.7607   [km]</COMMENT>
        <COMMENT>Inclination= 98.6766   [deg]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2017-225T19:26:05.214</TIME_LASTOB_START>
          <TIME_LASTOB_END>2017-225T19:26:05.214</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">3.459</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">3.4594</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>1344</OBS_AVAILABLE>
          <OBS_USED>1341</OBS_USED>
          <TRACKS_AVAILABLE>192</TRACKS_AVAILABLE>
          <TRACKS_USED>192</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">99.32</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.035</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">11.2605</AREA_PC>
          <CD_AREA_OVER_MASS units="m**2/kg">0.024828062</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.0194709</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.000011024</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-837.964597</X>
          <Y units="km">-817.188717</Y>
          <Z units="km">7094.136015</Z>
          <X_DOT units="km/s">-2.670646534</X_DOT>
          <Y_DOT units="km/s">6.931563469</Y_DOT>
          <Z_DOT units="km/s">0.482778663</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">37.80205677463017</CR_R>
          <CT_R units="m**2">-103.8317277049028</CT_R>
          <CT_T units="m**2">28218.51661178311</CT_T>
          <CN_R units="m**2">7.433349391917346</CN_R>
          <CN_T units="m**2">-23.7133171305943</CN_T>
          <CN_N units="m**2">2.485621929200129</CN_N>
          <CRDOT_R units="m**2/s">0.0834394490071935</CRDOT_R>
          <CRDOT_T units="m**2/s">-29.14659920835372</CRDOT_T>
          <CRDOT_N units="m**2/s">0.01990804257226883</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">0.03012197293754171</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-0.03896392265330499</CTDOT_R>
          <CTDOT_T units="m**2/s">0.07137473967365741</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.007658785552410726</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.00004910033743422013</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.00004020739250295409</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.0006600490476768472</CNDOT_R>
          <CNDOT_T units="m**2/s">0.0199403145955776</CNDOT_T>
          <CNDOT_N units="m**2/s">0.00120604724759979</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.00002153667710575869</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.000000707514657153387</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.000005835063371256877</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">-0.00179727733698124</CDRG_R>
          <CDRG_T units="m**3/kg">0.8503708017126617</CDRG_T>
          <CDRG_N units="m**3/kg">-0.0003444111698285526</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">-0.0008790940745694545</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0.0000007509770805601214</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0.0000006206210973378922</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.00002696026315296769</CDRG_DRG>
          <CSRP_R units="m**3/kg">0.01610235559429099</CSRP_R>
          <CSRP_T units="m**3/kg">-0.02112644092465555</CSRP_T>
          <CSRP_N units="m**3/kg">0.003158497008939728</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">0.00001159020531212033</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">-0.00001662704054931619</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">0.0000001397319744537229</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">-0.00000005092971857225127</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.000006957730771177727</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>31746</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>FENGYUN 1C DEB</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>NONE</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
        <GRAVITY_MODEL>EGM_96: 36D 36O</GRAVITY_MODEL>
        <ATMOSPHERIC_MODEL>JBH09</ATMOSPHERIC_MODEL>
        <N_BODY_PERTURBATIONS>MOON,SUN</N_BODY_PERTURBATIONS>
        <SOLAR_RAD_PRESSURE>YES</SOLAR_RAD_PRESSURE>
        <EARTH_TIDES>YES</EARTH_TIDES>
        <INTRACK_THRUST>NO</INTRACK_THRUST>
      </metadata>
      <data>
        <COMMENT>Apogee Altitude= 832.2902   [km]</COMMENT>
        <COMMENT>Perigee Altitude= 760.2446   [km]</COMMENT>
        <COMMENT>Inclination= 98.7226   [deg]</COMMENT>
        <odParameters>
          <TIME_LASTOB_START>2017-225T03:18:06.912</TIME_LASTOB_START>
          <TIME_LASTOB_END>2017-225T03:18:06.912</TIME_LASTOB_END>
          <RECOMMENDED_OD_SPAN units="d">14.746</RECOMMENDED_OD_SPAN>
          <ACTUAL_OD_SPAN units="d">14.7458</ACTUAL_OD_SPAN>
          <OBS_AVAILABLE>34</OBS_AVAILABLE>
          <OBS_USED>34</OBS_USED>
          <TRACKS_AVAILABLE>11</TRACKS_AVAILABLE>
          <TRACKS_USED>11</TRACKS_USED>
          <RESIDUALS_ACCEPTED units="%">99.123</RESIDUALS_ACCEPTED>
          <WEIGHTED_RMS>1.4</WEIGHTED_RMS>
        </odParameters>
        <additionalParameters>
          <AREA_PC units="m**2">0.0113</AREA_PC>
          <CD_AREA_OVER_MASS units="m**2/kg">0.475188195</CD_AREA_OVER_MASS>
          <CR_AREA_OVER_MASS units="m**2/kg">0.126500199</CR_AREA_OVER_MASS>
          <SEDR units="W/kg">0.00024189</SEDR>
        </additionalParameters>
        <stateVector>
          <X units="km">-842.242641</X>
          <Y units="km">-811.267289</Y>
          <Z units="km">7094.252034</Z>
          <X_DOT units="km/s">-2.721887601</X_DOT>
          <Y_DOT units="km/s">6.894980919</Y_DOT>
          <Z_DOT units="km/s">0.460446534</Z_DOT>
        </stateVector>
        <covarianceMatrix>
          <CR_R units="m**2">1085.500990335859</CR_R>
          <CT_R units="m**2">-43700.13951498373</CT_R>
          <CT_T units="m**2">17175785.05459546</CT_T>
          <CN_R units="m**2">504.7711809061079</CN_R>
          <CN_T units="m**2">-949.2934326385051</CN_T>
          <CN_N units="m**2">456.3276116320744</CN_N>
          <CRDOT_R units="m**2/s">44.56673548683231</CRDOT_R>
          <CRDOT_T units="m**2/s">-17796.46963565303</CRDOT_T>
          <CRDOT_N units="m**2/s">0.8167604827329958</CRDOT_N>
          <CRDOT_RDOT units="m**2/s**2">18.44086732165904</CRDOT_RDOT>
          <CTDOT_R units="m**2/s">-1.041119375404757</CTDOT_R>
          <CTDOT_T units="m**2/s">12.77564098123014</CTDOT_T>
          <CTDOT_N units="m**2/s">-0.5209517087151387</CTDOT_N>
          <CTDOT_RDOT units="m**2/s**2">-0.01250257448665837</CTDOT_RDOT>
          <CTDOT_TDOT units="m**2/s**2">0.001053719905683933</CTDOT_TDOT>
          <CNDOT_R units="m**2/s">0.6083982242906582</CNDOT_R>
          <CNDOT_T units="m**2/s">1.662012745022279</CNDOT_T>
          <CNDOT_N units="m**2/s">0.6014583550689848</CNDOT_N>
          <CNDOT_RDOT units="m**2/s**2">-0.001304942606337937</CNDOT_RDOT>
          <CNDOT_TDOT units="m**2/s**2">-0.0006372891143573776</CNDOT_TDOT>
          <CNDOT_NDOT units="m**2/s**2">0.001804866152910259</CNDOT_NDOT>
          <CDRG_R units="m**3/kg">-1.158205211653789</CDRG_R>
          <CDRG_T units="m**3/kg">430.1076640415377</CDRG_T>
          <CDRG_N units="m**3/kg">-0.03294978917542529</CDRG_N>
          <CDRG_RDOT units="m**3/(kg*s)">-0.4454350302781096</CDRG_RDOT>
          <CDRG_TDOT units="m**3/(kg*s)">0.0003817936163843307</CDRG_TDOT>
          <CDRG_NDOT units="m**3/(kg*s)">0.0002335398164136709</CDRG_NDOT>
          <CDRG_DRG units="m**4/kg**2">0.01096837033037034</CDRG_DRG>
          <CSRP_R units="m**3/kg">0.2063933308006573</CSRP_R>
          <CSRP_T units="m**3/kg">2.324126875074192</CSRP_T>
          <CSRP_N units="m**3/kg">0.05929634273857674</CSRP_N>
          <CSRP_RDOT units="m**3/(kg*s)">-0.002727966957129622</CSRP_RDOT>
          <CSRP_TDOT units="m**3/(kg*s)">-0.0002174091001463425</CSRP_TDOT>
          <CSRP_NDOT units="m**3/(kg*s)">-0.00008633501944362341</CSRP_NDOT>
          <CSRP_DRG units="m**4/kg**2">0.000005659589776659712</CSRP_DRG>
          <CSRP_SRP units="m**4/kg**2">0.00009114792222005584</CSRP_SRP>
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
