<?xml version="1.0" encoding="UTF-8"?>
<nrml xmlns="http://openquake.org/xmlns/nrml/0.5">
 <fragilityModel id="rockassess-fragility" assetCategory="buildings" lossCategory="structural">
  <description>rockassess fragility of free-standing rigid blocks: MSA over 4 record(s), IM pga, levels 0.1-0.7 g</description>
  <limitStates>theta_gt_0p1 theta_gt_0p5 theta_gt_1 overturn</limitStates>
  <fragilityFunction id="transformer-T1" format="continuous" shape="logncdf">
   <imls imt="PGA" minIML="0.1" maxIML="0.7"/>
   <params ls="theta_gt_0p1" mean="0.6827335746510911" stddev="0.3235837637983265"/>
   <params ls="theta_gt_0p5" mean="0.6827335746510911" stddev="0.3235837637983265"/>
   <params ls="theta_gt_1" mean="0.7269681303260915" stddev="0.2759770023500088"/>
   <params ls="overturn" mean="0.7269681303260915" stddev="0.2759770023500088"/>
  </fragilityFunction>
  <fragilityFunction id="tomb" format="continuous" shape="logncdf">
   <imls imt="PGA" minIML="0.1" maxIML="0.7"/>
   <params ls="theta_gt_0p1" mean="0.20045453807517757" stddev="0.1804056504207453"/>
   <params ls="theta_gt_0p5" mean="0.6483751538168283" stddev="0.5835265315724983"/>
   <params ls="theta_gt_1" mean="0.6483751538168283" stddev="0.5835265315724983"/>
   <params ls="overturn" mean="0.6483751538168283" stddev="0.5835265315724983"/>
  </fragilityFunction>
  <fragilityFunction id="plinth" format="discrete">
   <imls imt="PGA">0.1 0.3 0.5 0.7</imls>
   <poes ls="theta_gt_0p1">0.0 0.0 0.0 0.0</poes>
   <poes ls="theta_gt_0p5">0.0 0.0 0.0 0.0</poes>
   <poes ls="theta_gt_1">0.0 0.0 0.0 0.0</poes>
   <poes ls="overturn">0.0 0.0 0.0 0.0</poes>
  </fragilityFunction>
  <fragilityFunction id="pier" format="continuous" shape="logncdf">
   <imls imt="PGA" minIML="0.1" maxIML="0.7"/>
   <params ls="theta_gt_0p1" mean="0.2034010454433975" stddev="0.20155059532077135"/>
   <params ls="theta_gt_0p5" mean="0.6840449820696467" stddev="0.6778218522022793"/>
   <params ls="theta_gt_1" mean="0.6840449896417983" stddev="0.6778218597055429"/>
   <params ls="overturn" mean="0.8085467111716146" stddev="0.8011909212464697"/>
  </fragilityFunction>
 </fragilityModel>
</nrml>
