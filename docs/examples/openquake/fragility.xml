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
  <fragilityFunction id="tomb" format="discrete">
   <imls imt="PGA">0.1 0.3 0.5 0.7</imls>
   <poes ls="theta_gt_0p1">0.0 1.0 1.0 1.0</poes>
   <poes ls="theta_gt_0p5">0.06595747381856913 0.3116364947101633 0.49238309822168635 0.6148129612473481</poes>
   <poes ls="theta_gt_1">0.06595747381856913 0.3116364947101633 0.49238309822168635 0.6148129612473481</poes>
   <poes ls="overturn">0.06595747381856913 0.3116364947101633 0.49238309822168635 0.6148129612473481</poes>
  </fragilityFunction>
  <fragilityFunction id="plinth" format="discrete">
   <imls imt="PGA">0.1 0.3 0.5 0.7</imls>
   <poes ls="theta_gt_0p1">0.0 0.0 0.0 0.0</poes>
   <poes ls="theta_gt_0p5">0.0 0.0 0.0 0.0</poes>
   <poes ls="theta_gt_1">0.0 0.0 0.0 0.0</poes>
   <poes ls="overturn">0.0 0.0 0.0 0.0</poes>
  </fragilityFunction>
  <fragilityFunction id="pier" format="discrete">
   <imls imt="PGA">0.1 0.3 0.5 0.7</imls>
   <poes ls="theta_gt_0p1">0.0 1.0 1.0 1.0</poes>
   <poes ls="theta_gt_0p5">0.06595747381856913 0.3116364947101633 0.49238309822168635 0.6148129612473481</poes>
   <poes ls="theta_gt_1">0.06595747381856913 0.3116364947101633 0.49238309822168635 0.6148129612473481</poes>
   <poes ls="overturn">0.09939484720006114 0.27539851582423314 0.3910976609429865 0.4738440639661285</poes>
  </fragilityFunction>
 </fragilityModel>
</nrml>
