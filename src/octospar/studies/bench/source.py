"""Which config a benchmark case times: a preset by name, or a YAML config file by path."""

from __future__ import annotations

from octospar.params import Config, load_config, preset
from octospar.params.config import PRESETS


def config_of(source: str) -> Config:
    """The config named by ``source``.

    Parameters
    ----------
    source
        A preset name (``thesis``, ``matched``, ...) or the path of a YAML config file (merged over
        its own ``preset:``, ``octospar`` by default, as ``--config`` everywhere).

    Returns
    -------
    Config
        The validated config.
    """
    return preset(source) if source in PRESETS else load_config(source)
