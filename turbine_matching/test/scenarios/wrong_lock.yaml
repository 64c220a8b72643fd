# Base of the wrong-lock rostest (test/rostest/wrong_lock.test, fixture test/wrong_lock_bag.py):
# the paper flight with a 20 s hover, so that after the decoy phase (the first 12 s) there is time
# to drop the wrong lock and re-acquire the real turbine.
base: paper_os1_64
name: wrong_lock
flight: {hover_s: 20.0}   # s
