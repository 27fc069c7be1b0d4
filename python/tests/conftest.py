"""The tests run from the repository root or anywhere: the package is python/handsim, the scenes are
the repository's (found through handsim.data_folder())."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
