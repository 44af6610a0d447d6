"""fixray: a fixed-point ray caster for small boards, and the host tool that drives it."""

__version__ = "0.1.0"
