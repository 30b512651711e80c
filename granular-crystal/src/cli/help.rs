//! The long help's epilogues of `crystal`, `run` and `paper`: the same rules, each naming only
//! the options its subcommand has (`crystal` has `--dt`/`--t-end`, a scene has `run.dt` and
//! `run.t_end`, `paper` has neither).

const DT_RULE: &str = "for every contact, the binary Hertz collision at the striker \
speed V gives the peak overlap d = (5 mu V^2 / (4 k))^(2/5), the linearised frequency \
w = sqrt(1.5 k d^(1/2) / mu) and the contact time t_c = 2.9433 d / V; \
dt = min(0.05 / w_max, t_c,min / 100). From the work-precision study (`granular-crystal accuracy`): against a converged run (RK4 at dt/8) every sensor's peak and arrival time is within 1e-3 (the target) for all four systems and the chain with verlet, rk4 and yoshida4, and the ideal crystals' peaks stay within 3e-4 (Verlet's worst, steel-ptfe, about 2.2e-4; t_c,min/70 would meet 1e-3 with 30 % fewer steps but not 3e-4); the step is 12-36x below the measured stability limits (0.117-0.363 t_c,min; docs/accuracy.md). For Hertz contacts w t_c = 4.03 for every contact, so the contact-time limit is the one that binds: w_max dt = 0.040. A run whose energy changes by more than 1 % (grows, or is lost) stops as unstable, naming the integrator, the step and a suggested dt; one that completes with an energy error above 3e-4 warns (stderr and summary.json accuracy_warning).";

const END_RULE: &str = "the run ends at twice the time t_pass at which the leading \
pulse has passed the farthest sensors (largest X): their |a| fell below 0.2 of its running \
maximum, after that maximum exceeded 1e-4 of the striker's peak acceleration; hard cap 0.05 s.";

const ANALYSIS: &str = "Analysis (per sensor, on |a| = sqrt(ax^2 + ay^2)): the leading pulse is the first local maximum reaching 0.5 of the record's largest |a|; its peak is refined by a parabola through 3 samples; the arrival time is the last upward crossing of 0.1 x that peak before it (interpolated). Front shape of the X1 line (column X8) from its peaks p(Y) (mirror rows averaged), r_mid = p(Y7)/p(Y10), r_edge = p(Y4)/p(Y10): squared if r_edge > 1, else directional if r_mid < 0.25, else circular if r_edge >= 0.5, else triangular (docs/conventions.md maps these names to the extended crystal's).

Ratios: summary.json records mass_ratio = m_c/m_s = 1.5 (sqrt2 - 1)^2 rho_c/rho_s (cylinder radius r = (sqrt2 - 1) R, height 2R) and stiffness_ratio = E_c/E_s, the coordinates of `regime-map`.";

const OUTPUTS: &str = "Outputs: DIR/summary.json, DIR/sensors.csv (t_s,<sensor>_ax,<sensor>_ay,... in s and m/s^2), DIR/force_field.csv (eq. 3 total compressive force per particle at the snapshot times), DIR/figures/*.svg|png, and on request DIR/trajectory.xyz or DIR/trajectory.dump (OVITO); the full list: docs/files.md.";

const EXIT: &str = "Exit codes: 0 success, 2 bad input (one-line message naming the field), 1 failure during a run.";

/// `crystal`: the step and end time can be fixed with `--dt` and `--t-end`.
pub fn crystal() -> String {
    format!(
        "Time step (automatic unless --dt): {DT_RULE}\n\nEnd time (automatic unless --t-end): {END_RULE}\n\n{ANALYSIS}\n\n{OUTPUTS}\n\n{EXIT}"
    )
}

/// `run`: the scene's `[run]` table fixes them.
pub fn run() -> String {
    format!(
        "Time step (automatic unless the scene sets run.dt): {DT_RULE}\n\nEnd time (automatic unless the scene sets run.t_end): {END_RULE}\n\n{ANALYSIS}\n\n{OUTPUTS}\n\nA scene with [disorder] runs an ensemble (see `granular-crystal ensemble --help`).\n\n{EXIT}"
    )
}

/// `paper`: always automatic.
pub fn paper() -> String {
    format!(
        "Time step (automatic): {DT_RULE}\n\nEnd time (automatic): {END_RULE}\n\n{ANALYSIS}\n\nOutputs: DIR/SYSTEM/ (the ideal crystal, as `crystal`), DIR/SYSTEM/mr-si/ and DIR/SYSTEM/sr-mi-rK/ (as `ensemble`); the full list: docs/files.md.\n\n{EXIT}"
    )
}

/// The program's own help: the subcommands have their own epilogues.
pub fn top() -> String {
    format!(
        "With no subcommand, runs `paper` (see `granular-crystal paper --help`); every subcommand's --help lists its own options and files.\n\n{EXIT}"
    )
}
