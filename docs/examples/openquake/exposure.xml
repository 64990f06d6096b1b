<?xml version="1.0" encoding="UTF-8"?>
<nrml xmlns="http://openquake.org/xmlns/nrml/0.5">
 <exposureModel id="blocks" category="buildings" taxonomySource="rockassess scene taxonomies">
  <description>Ten of each block of docs/examples/openquake/scene.toml at one site</description>
  <conversions>
   <costTypes>
    <costType name="structural" type="per_asset" unit="EUR"/>
   </costTypes>
  </conversions>
  <assets>
   <asset id="transformers" number="10" taxonomy="transformer-T1">
    <location lon="23.70" lat="38.00"/>
    <costs><cost type="structural" value="50000"/></costs>
   </asset>
   <asset id="tombs" number="10" taxonomy="tomb">
    <location lon="23.70" lat="38.00"/>
    <costs><cost type="structural" value="2000"/></costs>
   </asset>
   <asset id="plinths" number="10" taxonomy="plinth">
    <location lon="23.70" lat="38.00"/>
    <costs><cost type="structural" value="5000"/></costs>
   </asset>
   <asset id="piers" number="10" taxonomy="pier">
    <location lon="23.70" lat="38.00"/>
    <costs><cost type="structural" value="10000"/></costs>
   </asset>
  </assets>
 </exposureModel>
</nrml>
