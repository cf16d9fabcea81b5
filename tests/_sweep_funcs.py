"""Module-level functions for the sweep tests (workers import them by name)."""


def square(x: float, fail_at: float | None = None) -> dict:
    if fail_at is not None and x == fail_at:
        raise ValueError(f"x = {x} is the failing case")
    return {"y": x * x}


def numba_threads(x: float) -> dict:
    """The numba thread count the case runs on."""
    import numba

    return {"threads": numba.get_num_threads()}
