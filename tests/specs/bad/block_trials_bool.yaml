# trials written as a boolean
# expect: 10:55 blocks[0].trials | must be an integer, got True
name: bad
seed: 1
objects: [navel_orange, beef_tomato]
policies:
  svr_wht: {type: svr-wht-v1, train: {demonstrations: 5}}
  gentle: {type: impedance-gentle-v1, train: {demonstrations: 5}}
blocks:
  - {name: main, policies: [svr_wht, gentle], trials: true}
