import os

from hypothesis import settings

# Deterministic, bounded property tests; no example database written into the tree.
settings.register_profile("parakin", deadline=None, max_examples=60, database=None, derandomize=True)
settings.register_profile("thorough", deadline=None, max_examples=1000, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "parakin"))
