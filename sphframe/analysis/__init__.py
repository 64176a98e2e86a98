"""Wave theory and wave/overtopping analysis (pure numpy, SI units).

- :mod:`.linear` — dispersion relation, wavemaker transfer functions, Madsen correction,
  linear velocity profile.
- :mod:`.waves` — zero crossing, harmonic amplitudes, Goda-Suzuki reflection analysis.
- :mod:`.overtopping` — mean and per-wave overtopping discharge, EurOtop smooth slope.
"""

from .linear import (
    biesel_transfer,
    deep_water_wavelength,
    flap_transfer,
    linear_velocity_profile,
    madsen_second_order_amplitude,
    piston_flap_transfer,
    piston_transfer,
    stroke_for_height,
    wavelength,
    wavenumber,
)
from .overtopping import (
    OvertoppingStatistics,
    eurotop_smooth_slope,
    mean_discharge,
    per_wave_statistics,
)
from .waves import (
    HarmonicResult,
    ReflectionResult,
    ZeroCrossingResult,
    harmonic_amplitudes,
    reflection_goda_suzuki,
    zero_crossing,
)

__all__ = [
    "wavenumber",
    "wavelength",
    "deep_water_wavelength",
    "piston_transfer",
    "flap_transfer",
    "piston_flap_transfer",
    "biesel_transfer",
    "stroke_for_height",
    "madsen_second_order_amplitude",
    "linear_velocity_profile",
    "zero_crossing",
    "harmonic_amplitudes",
    "reflection_goda_suzuki",
    "ZeroCrossingResult",
    "HarmonicResult",
    "ReflectionResult",
    "mean_discharge",
    "per_wave_statistics",
    "eurotop_smooth_slope",
    "OvertoppingStatistics",
]
