"""planscope_ompl: OMPL's planners (PyPI `ompl`) recorded to planscope logs.

`python -m planscope_ompl CFG --planner rrt -o run.mcap` plans on an OMPL.app problem with OMPL's
PRM, RRT, RRTConnect or KPIECE1, checking states with FCL (`omplapp`), and writes every state
check and every motion check, with its outcome, as planscope events (`bridge`).
"""
