"""Wave theory and wave/overtopping analysis (pure numpy, SI units).

- :mod:`.linear` — dispersion relation, wavemaker transfer functions, Madsen correction,
  linear velocity profile.
- :mod:`.waves` — zero crossing, harmonic amplitudes, Goda-Suzuki reflection analysis.
- :mod:`.overtopping` — mean and per-wave overtopping discharge (regular and irregular seas), EurOtop
  smooth slope (mean/design q, its 5-95 % band, Ru2%, Pov, Weibull volumes and Vmax).
- :mod:`.spectra` — JONSWAP and Pierson-Moskowitz spectra, random-phase synthesis, spectral
  moments (Hm0, Tp, Tm-1,0, Tm01, Tm02), Mansard & Funke three-gauge reflection analysis.
"""

from sphframe.analysis.linear import (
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
from sphframe.analysis.overtopping import (
    EurotopVolumes,
    IrregularOvertopping,
    OvertoppingStatistics,
    eurotop_overtopping_volumes,
    eurotop_runup_2percent,
    eurotop_smooth_slope,
    eurotop_smooth_slope_band,
    irregular_overtopping,
    mean_discharge,
    per_wave_statistics,
    quiet_lag,
    wave_boundaries,
)
from sphframe.analysis.spectra import (
    MansardFunkeResult,
    SpectralParameters,
    SpectrumEstimate,
    WaveComponents,
    jonswap,
    pierson_moskowitz,
    random_phase_components,
    reflection_mansard_funke,
    spectral_parameters,
    wave_spectrum,
)
from sphframe.analysis.waves import (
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
    "irregular_overtopping",
    "IrregularOvertopping",
    "wave_boundaries",
    "quiet_lag",
    "eurotop_smooth_slope_band",
    "eurotop_runup_2percent",
    "eurotop_overtopping_volumes",
    "EurotopVolumes",
    "jonswap",
    "pierson_moskowitz",
    "random_phase_components",
    "WaveComponents",
    "wave_spectrum",
    "SpectrumEstimate",
    "spectral_parameters",
    "SpectralParameters",
    "reflection_mansard_funke",
    "MansardFunkeResult",
]
