"""Parameters of the fault manager (names as in INTERFACE.md; ``lambda`` is ``lambda_``)."""

from dataclasses import dataclass
from math import pi
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent / "data"


@dataclass
class Params:
    # sampling and estimation (paper, section 3.3)
    T_0: float = 1e-3  #: sample time [s]
    d: int = 20  #: delay of the estimator's data and of the soft sensor's start [samples]
    lambda_: float = 0.9995  #: forgetting factor of the DSFI estimators
    n_min: int = 200  #: data pairs per branch before the first estimate (Fig. 7: zeros until then)
    f_svf: float = 40.0  #: corner frequency of the state-variable filters [Hz]
    y_V_min: float = 2e-5  #: spool near null [m]: below it the estimator's data enter without forgetting
    #: (axis at rest) and the diagnoser sees no direction
    theta_refresh: int = 50  #: samples between back substitutions for the soft sensor (50 ms against the
    #: estimator's 2 s memory; at a detection the estimate is refreshed at once)

    # geometry (DEVELOPERS.md, nominal)
    A_A: float = pi / 4 * 0.050**2
    A_B: float = pi / 4 * (0.050**2 - 0.032**2)
    V_0A: float = 1.0e-4
    V_0B: float = 1.2e-4
    stroke: float = 0.300
    p_S_nom: float = 80e5  #: supply pressure set point [Pa] (scaling only)
    y_V_max: float = 1e-3  #: spool travel at |u| = 1 [m] (scaling, plausibility)
    p_T: float = 0.0  #: tank pressure assumed by the models [Pa]
    p_sensor_range: float = 160e5

    # fault detection: parity equations
    W: int = 50  #: window of the bounded output-error residuals [samples]
    thresholds: tuple[float, ...] | None = None  #: r_1..r_5 threshold floors c0 [m]; None: from the
    #: commissioning file
    threshold_slopes: tuple[float, ...] | None = None  #: r_1..r_5 threshold slopes c1 [m/m of travel in
    #: the window]; None: file
    spread_threshold: float = 0.0  #: bound s0 of the residual spread max-min for the position-sensor
    #: rules [m]; 0: from the commissioning file (absent: 2 max thr_i)
    spread_slope: float = 0.0  #: its slope s1 [m/m of travel]; used when spread_threshold > 0
    threshold_margin: float = 1.5  #: margin on the largest fault-free |r_i| (used by commissioning)
    commissioning_file: str = ""  #: "" = the packaged data/commissioning.json
    t_startup: float = 0.1  #: no symptoms before the axis has run this long [s] (start transient)
    tau_T: float = 1.0  #: time constant of the T_P low-pass that selects the temperature-dependent
    #: parity parameters [s] (the fluid warms over minutes; the sensor's noise
    #: of ~0.1 K must not re-select them every sample)
    W_long: int = 400  #: the second, longer residual window [samples]; its thresholds come from
    #: the commissioning file (commissioned with the same W_long), else unused
    t_fit: float = 2.0  #: never harm: the model must have run this long inside the commissioned
    #: envelope without a symptom before its residuals diagnose anything [s]
    fit_travel: float = 0.02  #: ... and have travelled this far meanwhile [m] (a standing axis shows
    #: nothing of its flow model)
    use_envelope: bool = True  #: False: the commissioned envelope is not checked (synthetic data in
    #: tests and experiments; never for operation)

    # spool residual (spool.py; beyond the paper): needs the valve command u from the host
    u_available: bool = False  #: the host gives u(k-1) at Manager.step (FMU input u connected)
    f_V: float = 80.0  #: natural frequency of the valve drive [Hz] (data sheet)
    zeta_V: float = 0.7  #: its damping
    y_V_threshold: float = 3e-6  #: threshold floor of the windowed y_V - model error [m] (sensor noise
    #: 1 um averages to 0.14 um over W = 50; a 1 % offset is 10 um)
    y_V_threshold_slope: float = 0.02  #: its slope per metre of model spool travel in the window (a
    #: drive 10 % off its data-sheet bandwidth lags by ~0.6 % of the travel)

    # fault diagnosis
    fuzzy_level: float = 0.5  #: least degree for a diagnosis
    fuzzy_level_alone: float = 0.3  #: least degree for a diagnosis when every other class is at least
    #: diagnosis_margin below it (after tie_break_dwell)
    fuzzy_width: float = 0.15  #: width of the membership transitions, relative to the threshold
    symptom_table_file: str = ""  #: "" = the packaged data/symptom_table.json; "paper" = physics default
    latch: bool = True  #: fault_detected / fault_class stay once set (single-fault assumption)
    direction_settle: int = 0  #: samples a direction must last before its symptoms are memorised; 0 = W
    diagnosis_margin: float = 0.3  #: lead over the runner-up class (both directions seen) for a decision
    diagnosis_dwell: int = 0  #: samples a class must stay unambiguous before it is latched; 0 = W
    #: (a newly seen direction's window has filled)
    tie_break_dwell: int = 0  #: the same when only the tie-break (best fit) makes it unambiguous;
    #: 0 = W_long (or W without a long window): a direction just seen
    #: has not shown yet how far its residuals will deflect

    # plausibility of the inputs (outside: the sensor is invalid)
    p_min: float = -5e5  #: [Pa]
    p_max_factor: float = 1.1  #: p_max = p_max_factor * p_sensor_range
    T_P_min: float = 233.15  #: [K]
    T_P_max: float = 423.15  #: [K]
    y_margin: float = 0.02  #: y may leave [0, stroke] by this much [m]
    y_V_factor: float = 1.5  #: |y_V| <= y_V_factor * y_V_max

    def commissioning_path(self) -> Path:
        return Path(self.commissioning_file) if self.commissioning_file else DATA_DIR / "commissioning.json"

    def symptom_table_path(self) -> Path | None:
        if self.symptom_table_file == "paper":
            return None
        return Path(self.symptom_table_file) if self.symptom_table_file else DATA_DIR / "symptom_table.json"

    def thresholds_for_plot(self, result: object = None) -> list[float]:
        """Thresholds of r_1..r_5 for plots: five floors c0 [m], or, given a recorded ``result``
        with fields r_1 ... (and y_V, p_*), nothing more: the floors (the adaptive part needs D).
        A commissioning file holds one row of floors per regime of the spool opening
        (faultmanager.regimes); the plot gets the lowest floor of each residual over the regimes."""
        if self.thresholds is not None:
            return [float(x) for x in self.thresholds]
        import json

        try:
            with open(self.commissioning_path()) as f:
                rows = json.load(f)["thresholds"]
        except FileNotFoundError:
            return [1e-3 * self.W / 50.0] * 5
        if rows and not isinstance(rows[0], (list, tuple)):
            rows = [rows]
        return [min(float(row[i]) for row in rows) for i in range(5)]
