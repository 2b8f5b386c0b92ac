<?xml version="1.0" ?>
<cdm id="CCSDS_CDM_VERS" version="1.0">
  <header>
    <CREATION_DATE>2010-03-12T22:31:12.000</CREATION_DATE>
    <ORIGINATOR>JSPOC</ORIGINATOR>
    <MESSAGE_ID>201113719185</MESSAGE_ID>
  </header>
  <body>
    <relativeMetadataData>
      <TCA>2010-03-13T22:37:52.618</TCA>
      <MISS_DISTANCE units="m">715</MISS_DISTANCE>
    </relativeMetadataData>
    <segment>
      <metadata>
        <OBJECT>OBJECT1</OBJECT>
        <OBJECT_DESIGNATOR>12345</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>SATELLITE A</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1997−030E</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>EPHEMERIS SATELLITE A</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>YES</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
      </metadata>
      <data>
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
        </covarianceMatrix>
      </data>
    </segment>
    <segment>
      <metadata>
        <OBJECT>OBJECT2</OBJECT>
        <OBJECT_DESIGNATOR>30337</OBJECT_DESIGNATOR>
        <CATALOG_NAME>SATCAT</CATALOG_NAME>
        <OBJECT_NAME>FENGYUN 1C DEB</OBJECT_NAME>
        <INTERNATIONAL_DESIGNATOR>1999-025AA</INTERNATIONAL_DESIGNATOR>
        <EPHEMERIS_NAME>NONE</EPHEMERIS_NAME>
        <COVARIANCE_METHOD>CALCULATED</COVARIANCE_METHOD>
        <MANEUVERABLE>NO</MANEUVERABLE>
        <REF_FRAME>EME2000</REF_FRAME>
      </metadata>
      <data>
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
        </covarianceMatrix>
      </data>
    </segment>
  </body>
</cdm>
