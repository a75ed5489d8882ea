//! Physical dimensions and unit suffixes. Numbers are SI; a written unit is
//! converted to SI and its dimension is checked against the field's.

use std::fmt;

/// Exponents of (kg, m, s), doubled so that `sqrt` stays exact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dim(pub [i8; 3]);

impl Dim {
    pub const NONE: Dim = Dim([0, 0, 0]);
    pub const LENGTH: Dim = Dim([0, 2, 0]);
    pub const TIME: Dim = Dim([0, 0, 2]);
    pub const MASS: Dim = Dim([2, 0, 0]);
    pub const VELOCITY: Dim = Dim([0, 2, -2]);
    pub const ACCEL: Dim = Dim([0, 2, -4]);
    pub const DENSITY: Dim = Dim([2, -6, 0]);
    pub const PRESSURE: Dim = Dim([2, -2, -4]);
    pub const FORCE: Dim = Dim([2, 2, -4]);
    pub const FREQUENCY: Dim = Dim([0, 0, -2]);

    pub fn times(self, o: Dim) -> Dim {
        Dim([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    pub fn over(self, o: Dim) -> Dim {
        Dim([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    pub fn pow(self, n: i8) -> Dim {
        Dim([self.0[0] * n, self.0[1] * n, self.0[2] * n])
    }
    /// `None` when a half-integer exponent would be halved again.
    pub fn sqrt(self) -> Option<Dim> {
        if self.0.iter().all(|e| e % 2 == 0) {
            Some(Dim([self.0[0] / 2, self.0[1] / 2, self.0[2] / 2]))
        } else {
            None
        }
    }
    /// The SI unit, as a file writes it: `m/s`, `kg/m3`, `Pa`; empty for a
    /// pure number; kg, m, s powers otherwise.
    pub fn si_unit(self) -> String {
        KNOWN.iter().find(|k| k.0 == self).map(|k| k.2.to_string()).unwrap_or_else(|| self.to_string())
    }

    pub fn name(self) -> String {
        KNOWN.iter().find(|k| k.0 == self).map(|k| k.1.to_string()).unwrap_or_else(|| self.to_string())
    }
}

/// The dimensions with a name, and their name and SI unit.
const KNOWN: [(Dim, &str, &str); 10] = [
    (Dim::NONE, "dimensionless", ""),
    (Dim::LENGTH, "length (m)", "m"),
    (Dim::TIME, "time (s)", "s"),
    (Dim::MASS, "mass (kg)", "kg"),
    (Dim::VELOCITY, "velocity (m/s)", "m/s"),
    (Dim::ACCEL, "acceleration (m/s2)", "m/s2"),
    (Dim::DENSITY, "density (kg/m3)", "kg/m3"),
    (Dim::PRESSURE, "stress (Pa)", "Pa"),
    (Dim::FORCE, "force (N)", "N"),
    (Dim::FREQUENCY, "frequency (Hz)", "Hz"),
];

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (e, sym) in self.0.iter().zip(["kg", "m", "s"]) {
            if *e == 0 {
                continue;
            }
            if e % 2 == 0 {
                let p = e / 2;
                parts.push(if p == 1 { sym.to_string() } else { format!("{sym}^{p}") });
            } else {
                parts.push(format!("{sym}^({e}/2)"));
            }
        }
        if parts.is_empty() {
            f.write_str("1")
        } else {
            f.write_str(&parts.join(" "))
        }
    }
}

/// The unit names the grammar reads (`unit_name` in grammar/dem.pest).
pub const UNIT_NAMES: &[&str] =
    &["m", "km", "cm", "mm", "s", "ms", "kg", "g", "Pa", "kPa", "MPa", "GPa", "N", "kN", "MN", "J", "Hz", "rad"];

/// Scale to SI and dimension of one unit name.
fn unit_name(name: &str) -> Option<(f64, Dim)> {
    Some(match name {
        "m" => (1.0, Dim::LENGTH),
        "km" => (1e3, Dim::LENGTH),
        "cm" => (1e-2, Dim::LENGTH),
        "mm" => (1e-3, Dim::LENGTH),
        "s" => (1.0, Dim::TIME),
        "ms" => (1e-3, Dim::TIME),
        "kg" => (1.0, Dim::MASS),
        "g" => (1e-3, Dim::MASS),
        "Pa" => (1.0, Dim::PRESSURE),
        "kPa" => (1e3, Dim::PRESSURE),
        "MPa" => (1e6, Dim::PRESSURE),
        "GPa" => (1e9, Dim::PRESSURE),
        "N" => (1.0, Dim::FORCE),
        "kN" => (1e3, Dim::FORCE),
        "MN" => (1e6, Dim::FORCE),
        "J" => (1.0, Dim::FORCE.times(Dim::LENGTH)),
        "Hz" => (1.0, Dim::FREQUENCY),
        "rad" => (1.0, Dim::NONE),
        _ => return None,
    })
}

/// Parses a compound unit such as `m/s`, `kg/m3`, `m/s^2`, `N*m`.
pub fn parse_unit(text: &str) -> Result<(f64, Dim), String> {
    let mut scale = 1.0;
    let mut dim = Dim::NONE;
    let mut divide = false;
    let mut rest = text;
    loop {
        let end = rest.find(['/', '*']).unwrap_or(rest.len());
        let atom = &rest[..end];
        let split = atom.find(|c: char| c == '^' || c == '-' || c.is_ascii_digit()).unwrap_or(atom.len());
        let (name, power) = atom.split_at(split);
        let power = power.trim_start_matches('^');
        let p: i32 = if power.is_empty() { 1 } else { power.parse().map_err(|_| format!("bad unit power in `{text}`"))? };
        let (s, d) = unit_name(name).ok_or_else(|| format!("unknown unit `{name}`"))?;
        let p = if divide { -p } else { p };
        scale *= s.powi(p);
        dim = dim.times(d.pow(p as i8));
        if end == rest.len() {
            break;
        }
        divide = rest.as_bytes()[end] == b'/';
        rest = &rest[end + 1..];
    }
    Ok((scale, dim))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn compound_units() {
        assert_eq!(parse_unit("m/s").unwrap(), (1.0, Dim::VELOCITY));
        assert_eq!(parse_unit("kg/m3").unwrap().1, Dim::DENSITY);
        assert_eq!(parse_unit("kg/m^3").unwrap().1, Dim::DENSITY);
        assert_eq!(parse_unit("m/s2").unwrap().1, Dim::ACCEL);
        assert_eq!(parse_unit("GPa").unwrap(), (1e9, Dim::PRESSURE));
        assert_eq!(parse_unit("kN").unwrap(), (1e3, Dim::FORCE));
        assert_eq!(Dim::PRESSURE.over(Dim::DENSITY).sqrt(), Some(Dim::VELOCITY));
    }
}
