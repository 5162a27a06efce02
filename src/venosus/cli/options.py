"""Option conventions shared by every ``venosus`` subcommand (README, "Command-line conventions").

* A flag whose value is not in SI base units names its unit (``--diameter-mm``, ``--vmax-cm-s``,
  ``--mesh-size-mm``, ``--a-wave-extra-mmhg``); a flag without a unit suffix takes SI (m, Pa, s, kg/m^3).
  Geometry parameters of ``dv --set NAME=VALUE`` are the named parameters of
  :mod:`venosus.threed.geometry`, in mm and degrees as the thesis gives them.
* A metavar names the kind of value: ``FILE``, ``DIR``, ``N`` (a count), or the unit (``M``, ``PA``,
  ``S``, ``MM``, ``MMHG``, ``CM_S``); every help text ends with its default when there is one.
* A renamed flag keeps its old spelling for one release: it still works and says so on stderr.
"""

from __future__ import annotations

import argparse
import sys


class _Deprecated(argparse.Action):
    """Store the value, and say on stderr which flag replaces the one given."""

    def __init__(self, option_strings, dest, new: str = "", **kw):
        self.new = new
        super().__init__(option_strings, dest, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"venosus: warning: {option_string} is deprecated and will be removed in the next release; "
              f"use {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def renamed(parser, new: str, old: str, **kw) -> None:
    """``new`` as the flag, ``old`` as its deprecated alias (same ``dest``, hidden from --help)."""
    action = parser.add_argument(new, **kw)
    parser.add_argument(old, dest=action.dest, action=_Deprecated, new=new, type=kw.get("type"),
                        help=argparse.SUPPRESS)
