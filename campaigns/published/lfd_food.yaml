# What seed 000 ("Human-Inspired Haptic-Enabled Learning from Prehensile Move
# Demonstrations", ../../../shared/seeds/000_*.txt) publishes about the evaluation that
# campaigns/lfd_food.yaml reruns, so a report can show the paper's figures beside ours.
#
# Not a campaign (graspcamp validate refuses it): a reference file. The paper prints Fig. 6
# as bars without their values; what its text states is below, quoted, with the section.
# Where the text gives a number, `paper` is that number; where it only says which way a
# result went, `expect` says it ("high", "low", "above", "below": a rate compared with a
# policy or threshold) and `paper` is null. Nothing here feeds a simulation or a policy.
#
# metric:
#   success_rate / damage_rate   pooled over the trials of `policy` in `blocks`, on
#                                `objects` (all when absent), trained on `trained_on`
#                                (any when absent); damage = quality < 4 (Table II)
#   mean_gain                    mean over `objects` of the per-object success rate of each
#                                of `policies`, minus that of `baseline` (percentage points)
#   wilcoxon_z / wilcoxon_p      the campaign's comparison `a` vs `b` (analysis section);
#                                p of the normal approximation, the paper's
paper: seed 000 (Lillienkiold, Rahal et al.)
campaigns: [lfd_food, lfd_food_small]  # the campaigns whose reports show these figures
findings:
  - id: teleop_success
    claim: haptic teleoperation succeeded in 46-68% of the moves
    quote: "the success rate for the teleoperation trials is not as high as one might expect (between 0.46 and 0.68)"
    where: Sec. V-D
    metric: demonstration_success
    paper: [0.46, 0.68]
  - id: svr_wht_trained
    claim: SVR-WHT is the most accurate policy, peaking at 100% on the trained produce
    quote: "the SVR-weighted policy using heat-map and time-series data (SVR-WHT) was the one with the highest levels of accuracy ... which peaked at 100% for SVR-WHT with all food items"
    where: Sec. V-D, Fig. 6
    metric: success_rate
    policy: svr_wht
    blocks: [tailored]
    objects: [aubergine, bell_pepper, lettuce, navel_orange, beef_tomato]
    paper: 1.0
    expect: high
  - id: heatmap_vs_misimi
    claim: both heat-map SVRs beat Misimi et al. 2018 on every produce, by 35% on average
    quote: "Both heat-map-based approaches (iv-v) outperformed Misimi et al. in all cases, performing on average 35% better"
    where: Sec. V-D
    metric: mean_gain
    policies: [svr_wh, svr_wht]
    baseline: misimi2018
    blocks: [tailored, baselines]
    paper: 0.35
    expect: above
  - id: wilcoxon_z
    claim: SVR-WHT vs Misimi et al., related-samples Wilcoxon signed-rank test by produce
    quote: "a related-samples Wilcoxon-signed-rank-test showed a significant difference in the performance (z = 1.997 and p = 0.046)"
    where: Sec. V-D
    metric: wilcoxon_z
    a: svr_wht
    b: misimi2018
    paper: 1.997
  - id: wilcoxon_p
    claim: that test is significant at 0.05 (p of the normal approximation of z, as SPSS reports)
    where: Sec. V-D
    metric: wilcoxon_p
    a: svr_wht
    b: misimi2018
    paper: 0.046
    expect: below
  - id: gentle_success
    claim: gentle impedance (1x the teleoperation mean force) fails to grasp
    quote: "The first approach (gentle grasp) did not damage the food, but it failed to successfully grasp the objects"
    where: Sec. V-D
    metric: success_rate
    policy: impedance_gentle
    blocks: [baselines]
    paper: null
    expect: low
  - id: gentle_damage
    claim: gentle impedance does not damage the food
    where: Sec. V-D
    metric: damage_rate
    policy: impedance_gentle
    blocks: [baselines]
    paper: 0.0
  - id: strong_success
    claim: strong impedance (2x) grasps very well
    quote: "the second approach (strong grasp) showed very good grasping performance"
    where: Sec. V-D
    metric: success_rate
    policy: impedance_strong
    blocks: [baselines]
    paper: null
    expect: high
  - id: strong_damage
    claim: strong impedance severely damages the food (red triangles of Fig. 6)
    quote: "the high force applied severely damaged the considered food"
    where: Sec. V-D, Fig. 6
    metric: damage_rate
    policy: impedance_strong
    blocks: [baselines]
    paper: null
    expect: high
  - id: light_to_heavy
    claim: a policy trained on lighter produce fails on heavier (lettuce-trained SVR-WHT on the aubergine)
    quote: "a policy trained using lettuce data fails to grasp an aubergine"
    where: Sec. V-D, Fig. 6 right
    metric: success_rate
    policy: svr_wht
    blocks: [transfer]
    trained_on: lettuce
    objects: [aubergine]
    paper: null
    expect: low
  - id: heavy_to_light
    claim: the reverse often works (aubergine-trained SVR-WHT on the lettuce), though it may bruise
    quote: "the opposite often works quite well, e.g. a policy trained using aubergine data succeeds at grasping the lettuce"
    where: Sec. V-D, Fig. 6 right
    metric: success_rate
    policy: svr_wht
    blocks: [transfer]
    trained_on: aubergine
    objects: [lettuce]
    paper: null
    expect: high
  - id: small_produce
    claim: success on the smaller tangerine and plum tomato is quite low (policies trained on their larger cousins)
    quote: "success rates for tangerines and plum tomatoes are quite low in respect to the others"
    where: Sec. V-D
    metric: success_rate
    policy: svr_wht
    blocks: [tailored]
    objects: [tangerine, plum_tomato]
    paper: null
    expect: low
