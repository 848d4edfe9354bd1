"""bipedcli: learning biped locomotion from demonstration (Nakanishi et al. 2004)."""

__version__ = "0.1.0"
