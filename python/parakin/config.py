"""Process-wide defaults.

``threads``: default thread count of batched calls (0 = all cores via rayon's global
pool, which honours ``RAYON_NUM_THREADS``; 1 = serial on the calling thread). Every
batched call also takes ``threads=`` explicitly. Results never depend on it.
"""

threads: int = 0


def set_threads(n: int) -> None:
    """Set the default thread count of batched calls (0 = all cores)."""
    global threads
    n = int(n)
    if n < 0:
        raise ValueError(f"threads must be >= 0, got {n}")
    threads = n
