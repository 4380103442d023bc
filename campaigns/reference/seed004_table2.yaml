# Published results of seed 004 (Table II), for comparison with campaigns/seed004_touch_primitives.yaml.
# Source: the paper's Table II (a) by object (Table I letters mapped to catalog ids) and (b) by
# direction; the text: 1914 handovers, 'around 86%' successful (1645 / 1914 = 85.95%), and 88% of
# the wrench taps on the back of the fingers rejected as false positives (Sec. IV-B).
# The paper publishes only these margins, not the zone x object cells.
campaign: seed004_touch_primitives
block: handover
policy: primitives
total: {successes: 1645, trials: 1914}
false_positive_rejection: {rejected_fraction: 0.88, taps: 10, block: bumps}
by_contact:
  D1: {successes: 58, failures: 8}
  D2: {successes: 63, failures: 3}
  D3: {successes: 61, failures: 5}
  D4: {successes: 62, failures: 4}
  D5: {successes: 63, failures: 3}
  D6: {successes: 65, failures: 1}
  D7: {successes: 65, failures: 1}
  D8: {successes: 66, failures: 0}
  D9: {successes: 59, failures: 7}
  D10: {successes: 63, failures: 3}
  D11: {successes: 56, failures: 10}
  D12: {successes: 59, failures: 7}
  D13: {successes: 53, failures: 13}
  I1: {successes: 66, failures: 0}
  I2: {successes: 58, failures: 8}
  I3: {successes: 58, failures: 8}
  I4: {successes: 63, failures: 3}
  I5: {successes: 63, failures: 3}
  I6: {successes: 63, failures: 3}
  I7: {successes: 52, failures: 14}
  I8: {successes: 48, failures: 18}
  P1: {successes: 56, failures: 10}
  P2: {successes: 54, failures: 12}
  P3: {successes: 47, failures: 19}
  P4: {successes: 50, failures: 16}
  P5: {successes: 45, failures: 21}
  P6: {successes: 54, failures: 12}
  P7: {successes: 40, failures: 26}
  P8: {successes: 35, failures: 31}
by_object:
  screwdriver: {successes: 71, failures: 16, paper_label: '(A)'}
  wrench: {successes: 84, failures: 3, paper_label: '(B)'}
  reel: {successes: 77, failures: 10, paper_label: '(C)'}
  battery_aa: {successes: 78, failures: 9, paper_label: '(D)'}
  pliers: {successes: 77, failures: 10, paper_label: '(E)'}
  plier: {successes: 80, failures: 7, paper_label: '(F)'}
  hammer: {successes: 65, failures: 22, paper_label: '(G)'}
  hotglue_gun: {successes: 78, failures: 9, paper_label: '(H)'}
  caliper: {successes: 68, failures: 19, paper_label: '(I)'}
  pen: {successes: 77, failures: 10, paper_label: '(J)'}
  stapler: {successes: 78, failures: 9, paper_label: '(K)'}
  bottle: {successes: 59, failures: 28, paper_label: '(L)'}
  torch: {successes: 70, failures: 17, paper_label: '(M)'}
  computer_mouse: {successes: 75, failures: 12, paper_label: '(N)'}
  cell_phone: {successes: 73, failures: 14, paper_label: '(O)'}
  eraser: {successes: 79, failures: 8, paper_label: '(P)'}
  lighter: {successes: 73, failures: 14, paper_label: '(Q)'}
  table_tennis_ball: {successes: 74, failures: 13, paper_label: '(R)'}
  human_hand: {successes: 82, failures: 5, paper_label: '(S)'}
  mug: {successes: 72, failures: 15, paper_label: '(T)'}
  can: {successes: 74, failures: 13, paper_label: '(U)'}
  teddy_bear: {successes: 81, failures: 6, paper_label: '(V)'}
