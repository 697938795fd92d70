//! Protein Data Bank (PDB) molecules as sphere sets: one van der Waals sphere per atom.
//!
//! Molecules are the paper's showcase for the distant-occluder pass (§5, Fig. 1d): every
//! atom is already a sphere, so no clustering is needed. This module reads the ATOM and
//! HETATM records of a PDB file (format v3.3, fixed columns) and gives each atom its
//! Bondi (1964) van der Waals radius.
//!
//! Columns used (1-based, inclusive): record name 1–6, atom name 13–16, residue name
//! 18–20, x 31–38, y 39–46, z 47–54, element 77–78. Only the first model is read: parsing
//! stops at the first `ENDMDL` (or `END`), so a trajectory file gives its first frame.
//!
//! # Element rule
//! The element comes from columns 77–78 when they hold one or two letters. Many
//! simulation files leave them blank (md_1u19.pdb), so otherwise it is inferred from the
//! atom name by the PDB alignment convention, pragmatically:
//! 1. Column 13 blank or a digit (`" CA "`, `"1HB "`, `" OW "`): the element is one letter,
//!    the first letter from column 14 on (C, H, O). This covers all standard residues.
//! 2. Column 13 a letter and the name four characters long starting with `H` (`"HG21"`,
//!    `"HH31"`): a hydrogen whose name overflowed into column 13, not mercury.
//! 3. Column 13 a letter in a HETATM record and columns 13–14 a known two-letter element
//!    (`"FE  "`, `"CA  "` for calcium, `"ZN  "`): that element. In ATOM records
//!    (polymer residues) a left-shifted name is taken as misaligned, so `"CA  "` is a
//!    carbon there.
//! 4. Otherwise the letter in column 13.
//!
//! Elements missing from the radius table get [`DEFAULT_RADIUS`] and are counted in
//! [`Molecule::unknown_elements`], so a caller can warn rather than silently mis-size.

use std::path::Path;

use glam::Vec3;

use super::text_file::read_text_file;
use super::{Aabb, SceneError, Sphere};

/// Radius in ångström for elements missing from the table: Bondi's value for the
/// common heavy atoms S and P, a middle-of-the-road size that neither vanishes nor
/// swallows neighbours.
pub const DEFAULT_RADIUS: f32 = 1.80;

/// Van der Waals radii in ångström from A. Bondi, "van der Waals Volumes and Radii",
/// J. Phys. Chem. 68 (1964) 441–451, for the elements that paper tabulates.
const BONDI_RADII: &[(&str, f32)] = &[
    ("H", 1.20),
    ("He", 1.40),
    ("Li", 1.82),
    ("C", 1.70),
    ("N", 1.55),
    ("O", 1.52),
    ("F", 1.47),
    ("Ne", 1.54),
    ("Na", 2.27),
    ("Mg", 1.73),
    ("Si", 2.10),
    ("P", 1.80),
    ("S", 1.80),
    ("Cl", 1.75),
    ("Ar", 1.88),
    ("K", 2.75),
    ("Ni", 1.63),
    ("Cu", 1.40),
    ("Zn", 1.39),
    ("Ga", 1.87),
    ("As", 1.85),
    ("Se", 1.90),
    ("Br", 1.85),
    ("Kr", 2.02),
    ("Pd", 1.63),
    ("Ag", 1.72),
    ("Cd", 1.58),
    ("In", 1.93),
    ("Sn", 2.17),
    ("Te", 2.06),
    ("I", 1.98),
    ("Xe", 2.16),
    ("Au", 1.66),
    ("Hg", 1.55),
    ("Tl", 1.96),
    ("Pb", 2.02),
    ("U", 1.86),
];

/// Two-letter element symbols recognised at column 13 of a HETATM atom name (rule 3):
/// the ions and metals that occur in PDB files.
const TWO_LETTER_ELEMENTS: &[&[u8; 2]] = &[
    b"HE", b"LI", b"BE", b"NE", b"NA", b"MG", b"AL", b"SI", b"CL", b"AR", b"CA", b"SC", b"TI", b"CR", b"MN",
    b"FE", b"CO", b"NI", b"CU", b"ZN", b"GA", b"GE", b"AS", b"SE", b"BR", b"KR", b"RB", b"SR", b"ZR", b"MO",
    b"RU", b"RH", b"PD", b"AG", b"CD", b"IN", b"SN", b"SB", b"TE", b"XE", b"CS", b"BA", b"LA", b"EU", b"GD",
    b"YB", b"OS", b"IR", b"PT", b"AU", b"HG", b"TL", b"PB", b"BI",
];

/// One atom of the first model.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// Element symbol with conventional capitalisation (`"C"`, `"Fe"`); `"X"` if the
    /// record names no letter at all.
    pub element: String,
    /// Atom name (columns 13–16), trimmed.
    pub name: String,
    /// Residue name (columns 18–20), trimmed.
    pub residue: String,
    /// Position in ångström, the file's own coordinates.
    pub position: Vec3,
    /// Whether the record was HETATM rather than ATOM.
    pub hetero: bool,
}

/// The atoms of a PDB file and their van der Waals spheres, in file order.
#[derive(Clone, Debug)]
pub struct Molecule {
    /// The file path (or the name given to [`parse_pdb`]), for messages and reports.
    pub source: String,
    pub atoms: Vec<Atom>,
    /// `spheres[i]` is `atoms[i]` with its radius.
    pub spheres: Vec<Sphere>,
    /// Atoms whose element is not in the radius table and got [`DEFAULT_RADIUS`].
    pub unknown_elements: usize,
    /// The distinct unknown element symbols, sorted, for a warning message.
    pub unknown_symbols: Vec<String>,
}

impl Molecule {
    /// Bounds of the spheres (atom centres grown by their radii).
    pub fn bounds(&self) -> Aabb {
        let mut bounds = Aabb::empty();
        for sphere in &self.spheres {
            bounds.extend(sphere.center() - Vec3::splat(sphere.radius));
            bounds.extend(sphere.center() + Vec3::splat(sphere.radius));
        }
        bounds
    }
}

/// Reads a PDB file; see the module documentation for the rules.
pub fn load_pdb(path: &Path) -> Result<Molecule, SceneError> {
    let text = read_text_file(path)?;
    parse_pdb(&text, &path.display().to_string())
}

/// Parses PDB text. `source` names it in errors (`source:line: ...`) and in the result.
pub fn parse_pdb(text: &str, source: &str) -> Result<Molecule, SceneError> {
    let mut atoms = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let line = line.trim_end_matches('\r').as_bytes();
        let record = record_name(line);
        match record {
            b"ATOM" | b"HETATM" => {
                let atom = parse_atom(line, record == b"HETATM").map_err(|message| SceneError::Pdb {
                    source: source.to_string(),
                    line: index + 1,
                    message,
                })?;
                atoms.push(atom);
            }
            // Only the first model: later ones are other frames or conformers of the same atoms.
            b"ENDMDL" | b"END" => break,
            _ => {}
        }
    }
    if atoms.is_empty() {
        return Err(SceneError::NoAtoms { source: source.to_string() });
    }

    let mut unknown_elements = 0;
    let mut unknown_symbols: Vec<String> = Vec::new();
    let spheres = atoms
        .iter()
        .map(|atom| {
            let radius = vdw_radius(&atom.element).unwrap_or_else(|| {
                unknown_elements += 1;
                if !unknown_symbols.contains(&atom.element) {
                    unknown_symbols.push(atom.element.clone());
                }
                DEFAULT_RADIUS
            });
            Sphere::new(atom.position, radius)
        })
        .collect();
    unknown_symbols.sort();
    Ok(Molecule { source: source.to_string(), atoms, spheres, unknown_elements, unknown_symbols })
}

/// Bondi van der Waals radius of an element symbol (any capitalisation), if tabulated.
pub fn vdw_radius(element: &str) -> Option<f32> {
    BONDI_RADII.iter().find(|(symbol, _)| symbol.eq_ignore_ascii_case(element)).map(|&(_, radius)| radius)
}

/// Columns 1–6 without trailing blanks (lines may be cut short after the name).
fn record_name(line: &[u8]) -> &[u8] {
    let field = &line[..line.len().min(6)];
    let end = field.iter().rposition(|&b| b != b' ').map_or(0, |last| last + 1);
    &field[..end]
}

fn parse_atom(line: &[u8], hetero: bool) -> Result<Atom, String> {
    // The z coordinate ends in column 54; everything after it is optional.
    if line.len() < 54 {
        return Err(format!("line has {} characters, fewer than the 54 needed for x, y and z", line.len()));
    }
    let x = coordinate(line, 31, 38, "x")?;
    let y = coordinate(line, 39, 46, "y")?;
    let z = coordinate(line, 47, 54, "z")?;
    let name_field = columns(line, 13, 16)?;
    let name = name_field.trim().to_string();
    let residue = columns(line, 18, 20)?.trim().to_string();
    let element = element_column(line).unwrap_or_else(|| infer_element(name_field.as_bytes(), hetero));
    Ok(Atom { element, name, residue, position: Vec3::new(x, y, z), hetero })
}

/// Columns `first..=last` (1-based) as text; the caller has checked the line is long enough.
fn columns(line: &[u8], first: usize, last: usize) -> Result<&str, String> {
    let bytes = line.get(first - 1..last.min(line.len())).unwrap_or_default();
    std::str::from_utf8(bytes).map_err(|_| format!("columns {first}-{last} are not plain text"))
}

fn coordinate(line: &[u8], first: usize, last: usize, axis: &str) -> Result<f32, String> {
    let field = columns(line, first, last)?.trim();
    match field.parse::<f32>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(_) => Err(format!("{axis} coordinate '{field}' (columns {first}-{last}) is not finite")),
        Err(_) => Err(format!("{axis} coordinate '{field}' (columns {first}-{last}) is not a number")),
    }
}

/// The element of columns 77–78 if they hold one or two letters.
fn element_column(line: &[u8]) -> Option<String> {
    let field = line.get(76..line.len().min(78))?;
    let symbol: Vec<u8> = field.iter().copied().filter(|&b| b != b' ').collect();
    let letters = !symbol.is_empty() && symbol.iter().all(u8::is_ascii_alphabetic);
    letters.then(|| capitalise(&symbol))
}

/// Element from the four-character atom name field by the rules in the module docs.
fn infer_element(name: &[u8], hetero: bool) -> String {
    let at = |i: usize| name.get(i).copied().unwrap_or(b' ');
    let first = at(0);
    if !first.is_ascii_alphabetic() {
        // Rule 1: one-letter element aligned to column 14 (after a blank or a digit).
        return name[1.min(name.len())..]
            .iter()
            .find(|b| b.is_ascii_alphabetic())
            .map_or_else(|| "X".to_string(), |&b| capitalise(&[b]));
    }
    let length = name.iter().filter(|&&b| b != b' ').count();
    if first.eq_ignore_ascii_case(&b'H') && length == 4 {
        return "H".to_string(); // Rule 2.
    }
    let pair = [first.to_ascii_uppercase(), at(1).to_ascii_uppercase()];
    if hetero && TWO_LETTER_ELEMENTS.contains(&&pair) {
        return capitalise(&pair); // Rule 3.
    }
    capitalise(&[first]) // Rule 4.
}

/// `b"FE"` -> `"Fe"`.
fn capitalise(symbol: &[u8]) -> String {
    symbol
        .iter()
        .enumerate()
        .map(|(i, &b)| if i == 0 { b.to_ascii_uppercase() } else { b.to_ascii_lowercase() } as char)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn infer(name: &str, hetero: bool) -> String {
        infer_element(name.as_bytes(), hetero)
    }

    #[test]
    fn element_inference_follows_the_column_convention() {
        assert_eq!(infer(" CA ", false), "C");
        assert_eq!(infer(" CA ", true), "C");
        assert_eq!(infer("CA  ", true), "Ca");
        assert_eq!(infer("CA  ", false), "C");
        assert_eq!(infer("FE  ", true), "Fe");
        assert_eq!(infer("1HB ", false), "H");
        assert_eq!(infer("3HG2", false), "H");
        assert_eq!(infer("HG21", false), "H");
        assert_eq!(infer("HG21", true), "H");
        assert_eq!(infer("HG  ", true), "Hg");
        assert_eq!(infer("HH31", true), "H");
        assert_eq!(infer(" OW ", true), "O");
        assert_eq!(infer(" CLA", false), "C");
        assert_eq!(infer("CL  ", true), "Cl");
        assert_eq!(infer(" SD ", false), "S");
        assert_eq!(infer(" 12 ", false), "X");
    }

    #[test]
    fn radii_table_is_case_insensitive() {
        assert_eq!(vdw_radius("C"), Some(1.70));
        assert_eq!(vdw_radius("cl"), Some(1.75));
        assert_eq!(vdw_radius("Fe"), None);
        assert!(BONDI_RADII.iter().all(|&(_, r)| r > 1.0 && r < 3.0));
    }
}
