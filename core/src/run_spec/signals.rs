//! The recorded signals of a run: one enum, so that CSV columns, websocket channels and
//! recording entity paths all come from one list. A run's cost counts them
//! ([`super::run_cost`]); the solver records them ([`crate::solver`]).

use serde::Serialize;

macro_rules! signals {
    ($( $(#[$attr:meta])* $variant:ident => ($name:literal, $label:literal, $unit:literal, ($display_unit:literal, $display_factor:literal), $path:literal, $about:literal) ),+ $(,)?) => {
        /// A recorded time history.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        pub enum Signal { $( $(#[$attr])* $variant ),+ }

        impl Signal {
            /// Every signal, in column order.
            pub const ALL: &'static [Signal] = &[ $( Signal::$variant ),+ ];
            /// Column name, with the unit in it.
            pub fn name(self) -> &'static str { match self { $( Signal::$variant => $name ),+ } }
            /// Short label for a person ("Body acceleration").
            pub fn label(self) -> &'static str { match self { $( Signal::$variant => $label ),+ } }
            /// SI unit, as text.
            pub fn unit(self) -> &'static str { match self { $( Signal::$variant => $unit ),+ } }
            /// The unit a person reads the signal in (plots, tables, the page's exports), e.g.
            /// "mm" for a length in metres; the SI unit where that reads well.
            pub const fn display_unit(self) -> &'static str { match self { $( Signal::$variant => $display_unit ),+ } }
            /// Factor from the SI value to the display unit's: value in `display_unit()` =
            /// SI value × `display_factor()` (1e3 for m → mm, 1 where the two units are one).
            pub const fn display_factor(self) -> f64 { match self { $( Signal::$variant => $display_factor ),+ } }
            /// Entity path in a recording (`/vehicle/sprung/accel`, …).
            pub fn entity_path(self) -> &'static str { match self { $( Signal::$variant => $path ),+ } }
            /// One line for a person.
            pub fn description(self) -> &'static str { match self { $( Signal::$variant => $about ),+ } }
        }
    };
}

signals! {
    Time => ("time_s", "Time", "s", ("s", 1.0), "/time", "simulation time"),
    Road => ("road_height_m", "Road height", "m", ("mm", 1e3), "/road/height", "road elevation q under the tyre"),
    SprungDisplacement => ("sprung_displacement_m", "Body displacement", "m", ("mm", 1e3), "/vehicle/sprung/displacement", "body displacement z_s from static equilibrium"),
    StatorDisplacement => ("stator_displacement_m", "Stator displacement", "m", ("mm", 1e3), "/vehicle/stator/displacement", "stator (axle) displacement z_st"),
    RotorDisplacement => ("rotor_displacement_m", "Rotor displacement", "m", ("mm", 1e3), "/vehicle/rotor/displacement", "rotor + wheel displacement z_r"),
    SprungAccel => ("sprung_accel_mps2", "Body acceleration", "m/s²", ("m/s²", 1.0), "/vehicle/sprung/accel", "body vertical acceleration"),
    SuspensionDeflection => ("suspension_deflection_m", "Suspension deflection", "m", ("mm", 1e3), "/vehicle/suspension/deflection", "suspension deflection z_s − z_st"),
    // The serde names keep the spelling they were published with.
    #[serde(rename = "TireDynamicLoad")]
    TyreDynamicLoad => ("tire_dynamic_load_n", "Tyre dynamic load", "N", ("N", 1.0), "/tire/dynamic_load", "tyre dynamic load F_t0 − F_z"),
    #[serde(rename = "TireVerticalForce")]
    TyreVerticalForce => ("tire_vertical_force_n", "Tyre vertical force", "N", ("N", 1.0), "/tire/fz", "total tyre vertical force F_z"),
    Eccentricity => ("eccentricity_m", "Eccentricity", "m", ("mm", 1e3), "/motor/eccentricity", "stator–rotor eccentricity e = e₀ + z_st − z_r"),
    UmpFy => ("ump_fy_n", "Vertical UMP", "N", ("N", 1.0), "/ump/fy", "vertical UMP on the stator"),
    UmpFx => ("ump_fx_n", "Horizontal UMP", "N", ("N", 1.0), "/ump/fx", "horizontal UMP on the stator"),
    DrivingForce => ("driving_force_n", "Driving force", "N", ("N", 1.0), "/tire/fx", "longitudinal tyre force F_x"),
    SlipRatio => ("slip_ratio", "Slip ratio", "1", ("–", 1.0), "/tire/slip", "longitudinal slip ratio s"),
    LoadTorque => ("load_torque_nm", "Load torque", "N·m", ("N·m", 1.0), "/motor/torque/load", "motor load torque T_L = (F_x + f F_z) r; with the rigid-ring tyre, the rim–ring twist torque"),
    ElectromagneticTorque => ("em_torque_nm", "Electromagnetic torque", "N·m", ("N·m", 1.0), "/motor/torque/electromagnetic", "electromagnetic torque T_e"),
    CurrentA => ("current_a_a", "Phase-a current", "A", ("A", 1.0), "/motor/current/a", "phase a current"),
    CurrentB => ("current_b_a", "Phase-b current", "A", ("A", 1.0), "/motor/current/b", "phase b current"),
    CurrentC => ("current_c_a", "Phase-c current", "A", ("A", 1.0), "/motor/current/c", "phase c current"),
    RotorSpeed => ("rotor_speed_rpm", "Rotor speed", "rpm", ("rpm", 1.0), "/motor/speed", "rotor (wheel) speed"),
    VoltageCommand => ("voltage_command_v", "Voltage command", "V", ("V", 1.0), "/motor/voltage_command", "speed-loop output u* = d·U_dc"),
    VehicleSpeed => ("vehicle_speed_mps", "Vehicle speed", "m/s", ("m/s", 1.0), "/vehicle/speed", "vehicle (road) speed v"),
}

impl Signal {
    /// Column index of this signal in a chunk or in the full history.
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn from_name(name: &str) -> Option<Signal> {
        Self::ALL.iter().copied().find(|s| s.name() == name)
    }
    /// The display unit and factor of the signals whose SI unit is `unit` (the table's choice;
    /// every signal of one SI unit has the same, a test checks), so that a quantity derived from
    /// signals — an index, a run outcome, a study's result — reads in the unit of its signals:
    /// `Signal::display_of_unit("m")` is `Some(("mm", 1e3))`; `None` for a unit no signal has.
    pub fn display_of_unit(unit: &str) -> Option<(&'static str, f64)> {
        Self::ALL.iter().find(|s| s.unit() == unit).map(|s| (s.display_unit(), s.display_factor()))
    }
}

/// Number of recorded signals.
pub const SIGNAL_COUNT: usize = Signal::ALL.len();

#[cfg(test)]
mod tests {
    use super::*;

    /// Every conversion the table may use: (SI unit, display unit, exact factor SI → display).
    const CONVERSIONS: [(&str, &str, f64); 2] = [("m", "mm", 1e3), ("1", "–", 1.0)];

    #[test]
    fn every_display_factor_is_the_conversion_its_units_name() {
        for s in Signal::ALL {
            let (si, disp, f) = (s.unit(), s.display_unit(), s.display_factor());
            if disp == si {
                assert_eq!(f, 1.0, "{}: shown in its SI unit {si}, so its factor is 1", s.name());
            } else {
                let known = CONVERSIONS.iter().find(|c| c.0 == si && c.1 == disp);
                let Some(&(_, _, want)) = known else { panic!("{}: no known conversion {si} → {disp}", s.name()) };
                assert_eq!(f, want, "{}: {si} → {disp} is × {want}", s.name());
            }
        }
    }

    #[test]
    fn every_length_in_metres_is_shown_in_millimetres() {
        let metres: Vec<Signal> = Signal::ALL.iter().copied().filter(|s| s.unit() == "m").collect();
        assert!(metres.contains(&Signal::Eccentricity) && metres.contains(&Signal::SuspensionDeflection));
        for s in metres {
            assert_eq!((s.display_unit(), s.display_factor()), ("mm", 1e3), "{}", s.name());
        }
        assert_eq!(Signal::display_of_unit("m"), Some(("mm", 1e3)));
        assert_eq!(Signal::display_of_unit("N"), Some(("N", 1.0)));
        assert_eq!(Signal::display_of_unit("J"), None, "no signal is in joules");
    }

    #[test]
    fn signals_of_one_si_unit_share_their_display_unit() {
        for a in Signal::ALL {
            for b in Signal::ALL.iter().filter(|b| b.unit() == a.unit()) {
                assert_eq!(
                    (a.display_unit(), a.display_factor()),
                    (b.display_unit(), b.display_factor()),
                    "{} vs {}",
                    a.name(),
                    b.name()
                );
            }
        }
    }
}
