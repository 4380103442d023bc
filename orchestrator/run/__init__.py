"""Running a campaign on Ray: the scheduler, training jobs (fits and RL), recording, progress,
cluster and station gates.
"""
