"""isphflume: a numerical wave flume on Incompressible SPH (Farhadi 2016)."""

__version__ = "0.1.0"
