"""Seed 004's soft hand: an under-actuated SoftHand-like MJCF with fingertip IMUs, handover episodes.

``hand`` builds the hand (one synergy tendon, compliant joints, six IMUs, a
Cartesian wrist), ``scene`` the handover model, ``zones`` the 29 contact zones,
``imu`` the 60 Hz stream and the paper's contact processing, ``episode`` the
handover and bump episodes, ``demonstrations`` the primitive-identification
demonstrations, ``runner`` the ``sim`` backend's entry for these trials.
"""
