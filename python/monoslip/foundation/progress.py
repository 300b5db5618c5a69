"""The progress bar of long work (a sweep's cases, a run's steps): tqdm's notebook widget
where ipywidgets is installed, its text bar (on stderr) otherwise."""

from __future__ import annotations


def bar(total: int, desc: str, unit: str, initial: int = 0, **options):
    """A tqdm bar of ``total`` ``unit`` (``initial`` of them done), labelled ``desc``; it
    shows the rate and the estimated time remaining."""
    try:  # the notebook widget bar needs ipywidgets; without it tqdm.auto warns
        import ipywidgets  # noqa: F401
        from tqdm.auto import tqdm
    except ImportError:
        from tqdm import tqdm  # the text bar, quietly

    return tqdm(total=total, initial=initial, desc=desc, unit=unit, **options)
