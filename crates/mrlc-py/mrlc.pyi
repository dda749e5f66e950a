"""mrlc: antagonistic magneto-rheological clutch actuators in a PD position loop.

The library mrlc-core with NumPy arrays: simulate the loop, find its limit
cycles exactly, predict them, bound the gains that keep it free of them,
map stability over two keys, measure cycles in logs, fit the model to
measured cycles.

Conventions (docs/python.md):

* SI units throughout; every name carries its unit (``time_s``,
  ``position_rad``, ``velocity_rad_s``, ``field1_a_m``, ``torque1_n_m``).
  kp is in A/rad, kd in A·s/rad.
* Every dict (and every ``Record``'s mapping) has exactly the keys of the
  corresponding CLI ``--json`` output; ``Record.to_json()`` is that output.
* Arrays are read-only NumPy arrays (float64 unless stated).
* Errors: ``OutOfRangeError`` (a ``ValueError``, with ``field``, ``value``,
  ``allowed``) for a value out of range; ``ValueError`` for other bad input;
  ``NumericalError`` (a ``RuntimeError``) when a computation fails or finds
  no answer.
"""

import os
from typing import Any, Iterator, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
State = Tuple[float, float, float, float]
"""(θ rad, θ̇ rad/s, H1 A/m, H2 A/m)."""
AxisSpec = Union[Tuple[str, float, float, int], str]
"""(key, start, stop, count) or "key=start:stop:count"; count values, both ends included."""

class OutOfRangeError(ValueError):
    """A value outside its allowed range (the library's ``OutOfRange``)."""

    field: str
    """The key or option, as the library names it (e.g. ``controller.kd_a_s_per_rad``, ``rtol``)."""
    value: float
    """The value given."""
    allowed: str
    """The allowed range in words, with its unit (e.g. ``>= 0 A·s/rad and finite``)."""

class NumericalError(RuntimeError):
    """A computation that failed or found no answer: the integration gave up,
    Newton did not converge, no periodic orbit or no boundary was found."""

def keys() -> list[dict[str, str]]:
    """Every key of the one vocabulary (``key``, ``unit``, ``meaning``): ``kp``,
    ``kd``, the tied keys (``magnetic.time_constant_s`` with k_T held,
    ``magnetic.lambda_per_s``, ``magnetic.c_per_m_s``) and every value of the
    preset TOML. The rows of ``mrlc preset keys``."""

class Preset:
    """A full parameter set (the model's values and the gains).

    ``set`` changes it in place, ``with_values`` returns a changed copy; every
    change is validated at once (nothing changes on error) and recorded in
    ``settings``, which every report names next to the preset, as the CLI
    records ``--set``.
    """

    @staticmethod
    def paper() -> Preset:
        """The built-in ``paper`` preset (docs/model.md gives every value's source)."""
    @staticmethod
    def builtin(name: Literal["paper", "paper-rig"]) -> Preset:
        """A built-in preset: ``paper``, or ``paper-rig`` (the paper's 1 kHz rig: a sampled loop, model.md §11)."""
    @staticmethod
    def load(source: Union[str, os.PathLike[str]]) -> Preset:
        """A preset from a TOML file (a path) or TOML text (a str with a newline or ``=``), validated."""
    @property
    def name(self) -> str:
        """The preset's name."""
    @property
    def settings(self) -> list[str]:
        """The settings applied since it was loaded, ``key=value``, in order."""
    @property
    def kp(self) -> float:
        """kp, A/rad."""
    @property
    def kd(self) -> float:
        """kd, A·s/rad."""
    def get(self, key: str) -> float:
        """The value of ``key`` (any key of ``mrlc.keys()``), in its unit."""
    def set(self, key: str, value: Union[float, str, None]) -> Preset:
        """Sets ``key`` to ``value`` in place (a number in the key's unit, a
        word for ``fluid.yield_stress.law``, or ``None`` (or ``"none"``) to
        leave an optional value out, e.g. ``driver.bandwidth_hz``) and returns
        this preset."""
    def with_values(
        self,
        values: Union[
            Mapping[str, Union[float, str, None]], Sequence[Tuple[str, Union[float, str, None]]]
        ],
    ) -> Preset:
        """A copy with every value applied in order, validated once (dependent
        values may come together)."""
    def copy(self) -> Preset:
        """A copy."""
    def to_toml(self) -> str:
        """The preset as TOML, loadable with ``Preset.load``."""
    def __eq__(self, other: object) -> bool: ...

class Record:
    """A library record with mapping access (``r["period_s"]``, ``r.keys()``,
    ``dict(r)``): exactly the keys of the CLI's ``--json``."""

    def to_dict(self) -> dict[str, Any]:
        """A fresh dict of the record."""
    def to_json(self) -> str:
        """The record as the CLI's ``--json`` prints it (pretty JSON, no trailing newline)."""
    def keys(self) -> list[str]: ...
    def values(self) -> list[Any]: ...
    def items(self) -> list[Tuple[str, Any]]: ...
    def get(self, key: str, default: Any = None) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __contains__(self, key: object) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...

class Trajectory(Record):
    """A record with the samples of a trajectory: 1-D arrays of equal length,
    the columns of the CLI's ``trajectory.csv``."""

    @property
    def time_s(self) -> FloatArray:
        """t, s."""
    @property
    def position_rad(self) -> FloatArray:
        """θ_l, the link angle, rad."""
    @property
    def velocity_rad_s(self) -> FloatArray:
        """θ̇_l, rad/s."""
    @property
    def field1_a_m(self) -> FloatArray:
        """H1, clutch 1's field, A/m."""
    @property
    def field2_a_m(self) -> FloatArray:
        """H2, clutch 2's field, A/m."""
    @property
    def current_a(self) -> FloatArray:
        """The coil current the clutches see, A (a sampled loop: the driver's)."""
    @property
    def commanded_current_a(self) -> FloatArray:
        """The current the driver is commanded, A (a sampled loop: the held,
        delayed controller output; otherwise equal to ``current_a``)."""
    @property
    def torque1_n_m(self) -> FloatArray:
        """Clutch 1's torque on the link, N·m."""
    @property
    def torque2_n_m(self) -> FloatArray:
        """Clutch 2's torque on the link, N·m."""
    @property
    def unsaturated_current_a(self) -> Optional[FloatArray]:
        """The command before the current limit, A, of a controller other
        than the PD (where a PID's windup shows); ``None`` for the PD."""
    @property
    def reference_rad(self) -> Optional[FloatArray]:
        """θ_ref, rad, of a run tracking a reference other than a step (a
        ramp, a sine, a table); ``None`` otherwise."""
    @property
    def tracking_error_rad(self) -> Optional[FloatArray]:
        """The tracking error θ_ref − θ_l, rad, beside ``reference_rad``;
        ``None`` when the run tracks no reference but a step."""
    @property
    def controller_states(self) -> dict[str, FloatArray]:
        """The controller's states by the law's names with their units
        (``integral_rad_s``, ``filtered_velocity_rad_s``, ``lead_state_a``,
        ``transfer_state_1``…), in the order of its states; empty for the PD."""
    @property
    def trajectory(self) -> dict[str, FloatArray]:
        """Every column by its ``trajectory.csv`` name, in that order, a
        tracking run's (``reference_rad``, ``tracking_error_rad``) and a
        controller's columns (``unsaturated_current_a``, its states) included."""

class Simulation(Trajectory):
    """One run: the summary (``summary.json``) and its samples."""

    @property
    def summary(self) -> dict[str, Any]:
        """Exactly the keys of ``summary.json`` / ``mrlc simulate --json``:
        ``preset``, ``settings``, ``kp_a_per_rad``, ``kd_a_s_per_rad``, ``class``
        (converged, limit_cycle, diverged, neutral, undetermined,
        quantization_cycle), ``decided_by``, ``amplitude_rad``, ``period_s``,
        ``frequency_hz``, ``growth_per_period``, ``termination``, ``stats``, ..."""

class Orbit(Trajectory):
    """The exact periodic orbit (``mrlc orbit --json``: ``period_s``,
    ``frequency_hz``, ``amplitude_rad``, ``multipliers``, ``stability``, ...)
    and one period of it, from its point on Σ (θ̇ = 0 falling, θ > 0) at
    t = 0 to t = period_s."""

class Branch(Record):
    """The orbit followed in one parameter: the library's ``Branch`` record
    (``parameter``, ``from``, ``to``, ``points``, ``end``, ``folds``,
    ``rejected_steps``, ``stats``) and per-point columns of ``branch.csv``."""

    @property
    def parameter_value(self) -> FloatArray:
        """The parameter at each point, in its unit."""
    @property
    def period_s(self) -> FloatArray:
        """T, s."""
    @property
    def frequency_hz(self) -> FloatArray:
        """1/T, Hz."""
    @property
    def amplitude_rad(self) -> FloatArray:
        """Half the peak-to-peak of θ, rad."""
    @property
    def position_max_rad(self) -> FloatArray:
        """Largest θ along the orbit, rad."""
    @property
    def position_min_rad(self) -> FloatArray:
        """Smallest θ along the orbit, rad."""
    @property
    def max_nontrivial_multiplier_modulus(self) -> FloatArray:
        """Largest |μ| of the non-trivial Floquet multipliers."""
    @property
    def stable(self) -> npt.NDArray[np.bool_]:
        """Whether each orbit is stable."""
    @property
    def columns(self) -> dict[str, npt.NDArray[Any]]:
        """Every column by its ``branch.csv`` name."""

class Fit(Record):
    """The record of ``mrlc fit --json``: ``free_keys``, ``parameters`` (per
    key: ``unit``, ``value``, ``std``, ``ci95``, ``ln_std``, ``initial``, in
    the key's unit), ``converged``, ``termination``, ``cost`` (χ²),
    ``degrees_of_freedom``, ``correlations``, ``singular_values``,
    ``points``, ``iterations``, ``warnings``, ``plan``, ``fit_time_s``,
    ``plan_time_s`` (without points only the plan and the times)."""

    @property
    def preset(self) -> Optional[Preset]:
        """The start preset with the fitted values (recorded in its
        ``settings``); None for a plan without points."""
    @property
    def point_columns(self) -> dict[str, Union[npt.NDArray[Any], list[str]]]:
        """Each point's fit as arrays, the columns of ``points.csv``:
        ``label`` (list), ``kp_a_per_rad``, ``kd_a_s_per_rad``,
        ``frequency_hz``, ``fitted_frequency_hz``, ``frequency_residual_std``,
        ``amplitude_rad`` (NaN: none), ``fitted_amplitude_rad``, ``stable``
        (bool), ..."""

class Nyquist(Record):
    """The record of ``nyquist.json`` and its curves as arrays."""

    @property
    def loop_columns(self) -> dict[str, FloatArray]:
        """The loop's curve (``nyquist.csv``): ``frequency_rad_s`` (rad/s),
        ``real_rad_per_n_m_s``, ``imag_rad_per_n_m_s`` (rad/(N·m·s))."""
    @property
    def locus_columns(self) -> dict[str, FloatArray]:
        """The −1/N(A) locus (``locus.csv``): ``velocity_amplitude_rad_s``
        (rad/s), ``describing_damping_n_m_s`` (N·m·s),
        ``real_rad_per_n_m_s``, ``imag_rad_per_n_m_s``."""

class Map(Record):
    """A stability map: the record of the map folder's ``summary.json`` and the
    points as 2-D arrays of shape (len(y_values), len(x_values)), row j at
    y_values[j], column i at x_values[i]."""

    class_names: list[str]
    """``class_names[code]`` is the class of ``class_code`` == code."""
    decided_by_names: list[str]
    """``decided_by_names[code]`` for ``decided_by_code``."""
    @property
    def summary(self) -> dict[str, Any]:
        """Exactly the keys of the map ``summary.json``: ``x``, ``y``, ``points``,
        ``classes``, ``hurwitz`` (the comparison with the exact boundary for
        fluid and paper damping), ``hurwitz_note``."""
    @property
    def x_name(self) -> str:
        """The first axis' key."""
    @property
    def y_name(self) -> str:
        """The second axis' key."""
    @property
    def x_values(self) -> FloatArray:
        """The first axis' values, in its unit."""
    @property
    def y_values(self) -> FloatArray:
        """The second axis' values, in its unit."""
    @property
    def class_code(self) -> npt.NDArray[np.uint8]:
        """Each point's class, an index into ``class_names``."""
    @property
    def amplitude_rad(self) -> FloatArray:
        """Amplitude of the last full period, rad (0 converged, NaN none)."""
    @property
    def frequency_hz(self) -> FloatArray:
        """Frequency of the last periods, Hz (NaN none)."""
    @property
    def growth_per_period(self) -> FloatArray:
        """A(last period)/A(period before) (NaN none)."""
    @property
    def decided_by_code(self) -> npt.NDArray[np.uint8]:
        """How each class was decided, an index into ``decided_by_names``."""
    @property
    def boundary(self) -> Optional[dict[str, Any]]:
        """For a (kp, kd) map: ``kp_a_per_rad`` (the map's kp values),
        ``kd_min_a_s_per_rad`` (the exact boundary, fluid damping; the sampled
        loop's discrete one for a sampled loop; NaN where no kd is stable),
        ``exact_boundary``, ``damping``. None for other axes."""
    @property
    def failures(self) -> list[dict[str, Any]]:
        """Points that could not be simulated: ``index``, ``x``, ``y``, ``reason``."""

def simulate(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    t_end: float = ...,
    x0: State = ...,
    sample_rate: Optional[float] = ...,
    rtol: float = ...,
    atol: float = ...,
    step: Optional[Tuple[float, float]] = ...,
    reference: Optional[Union[str, dict[str, Any]]] = ...,
    settling: Optional[float] = ...,
    pulse: Optional[Tuple[float, float, float]] = ...,
    current_limit: Optional[float] = ...,
    max_steps: int = ...,
    max_samples: int = 10_000_000,
) -> Simulation:
    """Simulates the closed loop (``mrlc simulate``) and decides its class.

    The keywords are the library's simulate request, with its defaults
    (the CLI's): kp A/rad, kd A·s/rad (default: the preset's); from ``x0``
    = (θ rad, θ̇ rad/s, H1 A/m, H2 A/m) ((0.5, 0, 0, 0)) to ``t_end`` s
    (300), sampled at ``sample_rate`` Hz (default: at least 100 Hz and 50
    samples a period of the loop's linear natural frequency; None: no
    samples, the summary only). ``step`` = (time s, θ_ref rad);
    ``reference`` a reference to track instead (docs/references.md):
    ``"ramp:RATE_RAD_S,T0_S,T1_S"``,
    ``"sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD]"``,
    ``"table:FILE.csv[,linear|cubic]"`` (columns time_s, position_rad) or
    ``{"table": {"time_s": [...], "position_rad": [...], "interpolation":
    "cubic"}}``; the summary's ``tracking`` is its report, read from
    ``settling`` s on (default: the run's second half; a tracking run is
    sampled for it even with ``sample_rate=None``). ``pulse`` =
    (start s, end s, current A), the paper's (2, 4, 0.1); ``current_limit``
    A. ``rtol`` (1e-8), ``atol`` (θ rad, θ̇ rad/s; 1e-10), ``max_steps``
    (10⁷): the integrator's. Refuses more than ``max_samples`` samples up
    front. An unknown keyword is a TypeError naming the one meant.
    """

def predict(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    damping: Literal["fluid", "paper"] = ...,
    roll_off: Literal["clutch_law_along_cycle", "clutch_law", "paper_dead_zone"] = ...,
) -> dict[str, Any]:
    """The limit cycle predicted without simulating (``mrlc predict --json``):
    ``linear`` model, ``hurwitz_stable``, ``corrected`` harmonic balance
    (``frequency_hz``, ``amplitude_rad``, ``stable``), the ``paper``'s eqs.
    24–27 as printed, ``eq30_frequency_hz``. Under a load acting at rest
    the corrected balance is the biased one, with ``corrected["bias"]``
    (``mean_position_rad``, ``mean_current_a``, ``rest_position_rad``,
    ...; docs/analysis.md) and no ``paper``."""

RangeSpec = Union[Mapping[str, Tuple[float, float]], Sequence[Union[str, Tuple[str, float, float]]]]
"""Uncertain values: ``{key: (lo, hi)}``, or ``["KEY=LO:HI", ...]`` / ``[(key, lo, hi), ...]``; each in its key's unit."""

def bound(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    simulated: Optional[bool] = ...,
    tolerance: float = ...,
    t_end: float = ...,
    max_t_end: float = ...,
    damping: Literal["fluid", "paper"] = ...,
    solve: Optional[str] = ...,
    confirm: bool = ...,
    ranges: Optional[RangeSpec] = ...,
) -> dict[str, Any]:
    """The gain bound for no limit cycle by every method (``mrlc bound --json``
    with the same flags): ``kd_min`` at kp (A/rad; default the preset's) or
    ``kp_max`` at kd (A·s/rad) when only kd is given, each with
    ``paper_eq29``, ``exact_paper_damping``, ``exact_fluid_damping``,
    ``simulated`` (bisection to ``tolerance``, probe runs of ``t_end`` up to
    ``max_t_end`` s; None when not simulated) and ``cycle_free``.

    With both kp and kd, the report of that operating point: ``kd_min`` at
    its kp, ``kp_max`` at its kd, and ``operating_point`` with
    ``kp_max_a_per_rad``, ``kd_min_a_s_per_rad``, ``cycle_free``,
    ``margins`` of the linearised loop (``gain_margin_factor``,
    ``gain_margin_db``, ``phase_margin_deg``, crossovers and
    ``bandwidth_hz`` in Hz, ``delay_margin_s``, ``dominant_pole``) and
    ``sides`` (which side of every boundary, with its relative margin).

    ``simulated``: default True for one gain, False for both (as the CLI).
    ``damping``: the linear damping of the margins, ``solved`` and
    ``robust`` (the bounds are given with both). ``solve``: a key of
    :func:`keys` whose boundary value at the gains is reported as
    ``solved`` (confirmed by simulating either side unless
    ``confirm=False``). ``ranges``: at most 4 uncertain values; ``robust``
    is the worst case of everything over their box."""

def orbit(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    rtol: float = ...,
    warmup_x0: State = ...,
    warmup_time: float = ...,
    samples: int = 1000,
) -> Orbit:
    """The exact periodic orbit by shooting (``mrlc orbit --json``) and one
    period as ``samples`` + 1 points. ``rtol`` is the shooting's (atol =
    rtol/10). Raises NumericalError when there is none (the loop settles),
    ValueError for a sampled loop."""

def continuation(
    preset: Preset,
    parameter: str,
    start: float,
    stop: float,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    max_step: float = ...,
) -> Branch:
    """The orbit followed in ``parameter`` (any key of ``mrlc.keys()``) from
    ``start`` to ``stop`` (its unit) by pseudo-arclength continuation
    (``mrlc continue``); ``max_step`` is the largest arclength step (the range is 1)."""

def map(
    preset: Preset,
    x: AxisSpec,
    y: AxisSpec,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    t_end: float = ...,
    x0: State = ...,
    rtol: float = ...,
    atol: float = ...,
    max_steps: int = ...,
    current_limit: Optional[float] = ...,
    threads: Optional[int] = None,
    max_points: int = 1_000_000,
) -> Map:
    """A stability map over two keys (``mrlc map``): every point simulated for
    ``t_end`` s from ``x0`` and classified, on ``threads`` worker threads
    (default one per core) with the interpreter released; Ctrl-C stops it.
    The gains not swept are kp, kd (default: the preset's). Refuses more than
    ``max_points`` points up front."""

def measure(
    time_s: npt.ArrayLike,
    position_rad: npt.ArrayLike,
    *,
    skip_before: Optional[float] = None,
    min_cycles: int = 3,
    steady_tolerance: float = 0.02,
    steady_floor: float = 0.001,
    hysteresis: float = 0.25,
    false_alarm_rate: float = 0.001,
    min_samples_per_period: float = 8.0,
    counts_per_rev: Optional[float] = None,
    log: str = "<arrays>",
) -> dict[str, Any]:
    """Whether samples of time (s, increasing) and position (rad) hold a
    cycle (``mrlc measure --json``, its ``log`` key being ``log``):
    ``verdict`` (``cycle`` or ``no_cycle``) and its ``detection``; for a
    cycle ``class``, ``frequency_hz`` ± ``frequency_std_hz``,
    ``amplitude_rad`` ± ``amplitude_std_rad``, ``growth_per_period``,
    ``warnings``, ``cycles``, ... ``skip_before`` (s) ignores earlier samples
    (default: the transient is found); ``counts_per_rev`` gives the
    quantisation step 2π/N (default: recognised). A log that cannot be
    measured (too coarsely sampled, too few cycles) raises ``ValueError``."""

def nyquist(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    damping: Literal["fluid", "paper"] = ...,
    roll_off: Literal["clutch_law", "paper_dead_zone"] = ...,
    loop_points: int = ...,
    locus_points: int = ...,
) -> Nyquist:
    """The Nyquist diagram of the linearised loop with the −1/N(A) locus of
    the clutch roll-off (``nyquist.json`` of ``mrlc describe --out``) at kp
    A/rad, kd A·s/rad (default: the preset's): ``loop_points``,
    ``locus``, ``locus_frequency_hz``, ``intersections`` (the predicted
    cycles: ``position_amplitude_rad``, ``frequency_hz``, ``stable``, ...).
    The along-cycle roll-off has no single locus (its describing function
    depends on the frequency) and is refused."""

PointsSpec = Union[npt.ArrayLike, Mapping[str, npt.ArrayLike]]
"""Rows (kp A/rad, kd A·s/rad, frequency_hz[, frequency_std_hz][, amplitude_rad][, amplitude_std_rad]), NaN: not given; or those columns by name."""
LogSpec = Union[Tuple[float, float, npt.ArrayLike, npt.ArrayLike], Tuple[float, float, npt.ArrayLike, npt.ArrayLike, str]]
"""(kp A/rad, kd A·s/rad, time_s, position_rad[, label]): an encoder log measured at those gains."""

def fit(
    preset: Preset,
    *,
    free: Union[str, Sequence[str]],
    paper: bool = False,
    points: Optional[PointsSpec] = None,
    logs: Optional[Sequence[LogSpec]] = None,
    frequency_rel_std: float = 0.01,
    amplitude_rel_std: float = 0.01,
    frequency_only: bool = False,
    plan: bool = False,
    plan_kp: Sequence[float] = (0.5, 1.0, 2.0, 4.0),
    plan_kd: Sequence[float] = (0.0, 0.01, 0.02, 0.05),
    plan_frequency_rel_std: float = 1e-3,
    plan_amplitude_rel_std: Optional[float] = None,
) -> Fit:
    """Fits the keys ``free`` of ``preset`` (the start values) so that the
    model's exact periodic orbits match measured cycles (``mrlc fit --json``
    with the same inputs; ``docs/fit.md``). Points, in this order: Fig. 13
    (``paper=True``: kp = 1 A/rad 1.9048 Hz, kp = 2 A/rad 2.4876 Hz, kd = 0),
    ``points``, and ``logs`` (each log's cycle measured as ``mrlc measure``
    does; it must be a settled limit cycle). A value without σ gets
    ``frequency_rel_std`` (``amplitude_rel_std``) of itself.

    ``plan=True``: each key's predicted σ after one more cycle at every
    ``plan_kp`` × ``plan_kd`` pair, at the fitted values (the preset's
    without points). Raises ``ValueError`` (``OutOfRangeError`` naming the
    field) for bad input, ``NumericalError`` when the model has no cycle at
    a point."""

def design(
    preset: Preset,
    *,
    kp: Optional[float] = ...,
    kd: Optional[float] = ...,
    ranges: Optional[RangeSpec] = ...,
    map_points: int = ...,
) -> dict[str, Any]:
    """The design report of ``preset`` at kp (A/rad) and kd (A·s/rad)
    (default: the preset's), as ``mrlc design`` computes it
    (``docs/design.md``): ``bound`` (the CLI's ``data/design.json``, the
    keys of ``mrlc bound --kp --kd --json``: margins, sides, ``solved`` τ_T
    confirmed by simulation, ``robust`` over ``ranges``), ``solve_note``
    (why τ_T has no boundary, else None), ``sampled``, ``outside`` (the
    cycle beyond the boundary: its gains, ``why``, the exact ``orbit`` or
    ``orbit_error``, the harmonic-balance ``prediction``, and ``run``),
    ``stability_map`` (``map_points`` per axis, each a run of 100 s; with
    ``ranges`` its ``robust_region``), ``kd_min_vs_time_constant``,
    ``nyquist_cycle`` and ``nyquist_operating_point`` (the CLI's
    ``nyquist_*.json``).

    The tables the CLI writes as CSV are dicts of NumPy columns with the
    CSV's names: ``stability_map["rows"]``,
    ``kd_min_vs_time_constant["rows"]``, ``outside["run"]["waveform"]``
    (``orbit_waveform.csv``), ``outside["run"]["trajectory"]``
    (``cycle_trajectory.csv``). ``map_points`` outside 3–60 raises
    ``OutOfRangeError``."""

def reproduce(preset: Optional[Preset] = None) -> dict[str, Any]:
    """The paper's claims checked on ``preset`` (default ``Preset.paper()``)
    as ``mrlc reproduce`` checks them: ``linearisation`` (b_lin with either
    damping, k_T, τ_T, J) and one dict per claim, ``fig6``, ``fig10``,
    ``fig11``, ``fig12``, ``prediction``, ``conditions``, ``frequency``,
    ``bandwidth``, ``rig``, each with ``number``, ``title``, ``paper`` (the
    statement and its source), ``errata``, ``verdict`` (``"holds"``,
    ``"holds_with_a_different_value"``, ``"does_not_hold"``) and the
    numbers, the paper's values and the tolerances it rests on.

    The tables behind the CLI's ``data/*.csv`` are dicts of NumPy columns
    with the CSV's names: ``fig6["rows"]`` (``fig06_torque_velocity.csv``),
    ``fig10["case"]["trajectory"]`` (``fig10_trajectory.csv``),
    ``fig12["below"]``/``["above"]["trajectory"]``, ``prediction["rows"]``
    (``eq24_27_predictions.csv``), ``conditions["rows"]``
    (``eq29_gains.csv``), ``frequency["rows"]``, ``bandwidth["rows"]``
    (``kd_min_vs_tau_t.csv``), ``rig["rows"]``. About 3 s on two cores."""
