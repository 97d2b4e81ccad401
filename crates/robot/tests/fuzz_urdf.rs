//! Mutation fuzzing of the URDF loader (urdf-rs underneath, then Foresight's nesting scan,
//! checks and builder), with the project's fuzz loop (`tests/fuzz/mod.rs`: seeded cases under
//! `catch_unwind`, timed, replayable with `FORESIGHT_FUZZ_CASE=k`). Half the cases are
//! URDF-aware edits that keep the XML well formed so that the checks behind the parser are
//! reached (numbers and attribute values replaced by edge values and other names, elements
//! duplicated, deep nesting around the bound); the other half are the loop's generic text and
//! byte mutations. Every case must end in a model or a typed [`RobotError`], never a panic or a
//! hang, and a model that loads must give finite FK, gravity, mass matrix and ABA at q = 0.
//!
//! `cargo test` runs 3,000 cases; the long run (counts in BENCHMARKS.md, "Fuzzing: URDF"):
//! `FORESIGHT_FUZZ_CASES=1000000 cargo test --release -p robot --test fuzz_urdf -- --nocapture`.
//! A stack overflow (what the nesting scan prevents) would abort the whole run.

#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

mod common;

use fuzz::Rng;
use robot::{aba, crba, fk, gravity, Data, Model, RobotError};
use std::cell::RefCell;
use std::collections::BTreeMap;

/// A small arm using most of what the loader reads: a fixed path from the base, revolute and
/// continuous joints, a locked side branch, a fixed tool, visuals, a Gazebo tag, a mimic and a
/// URDF 1.2 acceleration limit.
const SMALL: &str = r#"<?xml version="1.0"?>
<robot name="fuzz" version="1.2">
  <!-- a comment -->
  <link name="world"/>
  <link name="base"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0 0 0.2" rpy="0.1 0 0"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry>
    <material name="red"><color rgba="1 0 0 1"/></material></visual></link>
  <link name="lower"><inertial><origin xyz="0.1 0 0"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.2 0.05 0.05"/></geometry></collision></link>
  <link name="wrist"><inertial><mass value="0.3"/>
    <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/></inertial></link>
  <link name="camera"><inertial><mass value="1e-4"/>
    <inertia ixx="1e-8" ixy="1e-8" ixz="1e-8" iyy="1e-8" iyz="1e-8" izz="1e-8"/></inertial></link>
  <link name="side"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.7854"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="1.5" acceleration="8"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="20" velocity="2"/><dynamics damping="0.7"/></joint>
  <joint name="twist" type="continuous"><parent link="lower"/><child link="wrist"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit effort="5" velocity="4"/>
    <mimic joint="elbow" multiplier="1" offset="0"/></joint>
  <joint name="cam" type="fixed"><parent link="wrist"/><child link="camera"/>
    <origin xyz="0.01 0.02 0.03" rpy="0 -1.5707963 0"/></joint>
  <joint name="pan" type="revolute"><parent link="upper"/><child link="side"/>
    <origin xyz="0 0.1 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="wrist"/><child link="tool"/>
    <origin xyz="0.05 0 0"/></joint>
  <gazebo reference="upper"><gravity>0</gravity></gazebo>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type></transmission>
</robot>
"#;

/// Pieces spliced in: XML structure, URDF keywords and numbers at the edges of the checks.
const TOKENS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "\"",
    "'",
    "=",
    "&amp;",
    "&lt;",
    "&#0;",
    "&#x1F600;",
    "&#xFFFFFFFF;",
    "&unknown;",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "<?xml?>",
    "<!DOCTYPE robot>",
    "</link>",
    "</joint>",
    "</robot>",
    "<link name=\"base\"/>",
    "<link name=\"tool\">",
    "<joint name=\"shoulder\" type=\"revolute\">",
    "<parent link=\"tool\"/>",
    "<child link=\"base\"/>",
    "<child link=\"world\"/>",
    "type=\"continuous\"",
    "type=\"fixed\"",
    "type=\"prismatic\"",
    "type=\"floating\"",
    "type=\"planar\"",
    "type=\"spherical\"",
    "type=\"bogus\"",
    "version=\"1.2\"",
    "version=\"9.9\"",
    "quat_xyzw=\"0 0 0 1\"",
    "quat_xyzw=\"0 0 0 0\"",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e309",
    "1e-320",
    "-0",
    "0",
    "-1",
    "1e3",
    "1001",
    "1e6",
    "1000001",
    "0x10",
    "1,5",
    " ",
    "\n",
    "\u{0}",
    "\u{FEFF}",
    "é",
    "<mass value=\"-1\"/>",
    "<inertia ixx=\"-1\"/>",
    "<axis xyz=\"0 0 0\"/>",
    "<limit lower=\"1\" upper=\"-1\" effort=\"-1\" velocity=\"-1\"/>",
];

/// Numbers at the edges of the checks (and not numbers at all).
const NUMBERS: &[&str] = &[
    "nan", "inf", "-inf", "1e308", "-1e308", "1e309", "1e-320", "-0", "0", "-1", "1e3", "1000.5",
    "1e6", "1000001", "1e-9", "-3e-9", "1e12", "2e12", "0x10", "1,5", "", "1 2",
];

/// Names an attribute value may be swapped for: links and joints of the seeds, and others.
const NAMES: &[&str] = &[
    "world",
    "base",
    "upper",
    "lower",
    "wrist",
    "camera",
    "side",
    "tool",
    "shoulder",
    "elbow",
    "twist",
    "right_l0",
    "right_hand",
    "right_j3",
    "head",
    "",
    "nowhere",
];

/// One random edit of `doc`. Most edits keep the XML well formed (a number or an attribute
/// value replaced) so that the checks behind the parser are reached; the rest break it.
fn mutate(doc: &mut Vec<u8>, rng: &mut Rng) {
    let at = rng.below(doc.len() + 1);
    let token = |rng: &mut Rng| TOKENS[rng.below(TOKENS.len())].as_bytes().to_vec();
    match rng.below(20) {
        0..=7 => {
            // The number starting at or after `at`, replaced by a token or a scaled copy.
            let Some(start) = doc[at..].iter().position(u8::is_ascii_digit) else {
                return;
            };
            let start = at + start;
            let end = start
                + doc[start..]
                    .iter()
                    .position(|c| !(c.is_ascii_digit() || b".eE-+".contains(c)))
                    .unwrap_or(doc.len() - start);
            let new = match rng.below(3) {
                0 => NUMBERS[rng.below(NUMBERS.len())].as_bytes().to_vec(),
                1 => format!("-{}", String::from_utf8_lossy(&doc[start..end])).into_bytes(),
                _ => format!("{:e}", 10f64.powi(rng.below(40) as i32 - 20)).into_bytes(),
            };
            doc.splice(start..end, new);
        }
        8..=10 => {
            // The attribute value after `at` (between the next two quotes), replaced.
            let Some(open) = doc[at..].iter().position(|&c| c == b'"') else {
                return;
            };
            let open = at + open + 1;
            let Some(close) = doc[open..].iter().position(|&c| c == b'"') else {
                return;
            };
            let value = match rng.below(2) {
                0 => NAMES[rng.below(NAMES.len())],
                _ => NUMBERS[rng.below(NUMBERS.len())],
            };
            doc.splice(open..open + close, value.bytes());
        }
        11 | 12 => {
            let t = token(rng);
            doc.splice(at..at, t);
        }
        13 if !doc.is_empty() => {
            let last = doc.len() - 1;
            doc[at.min(last)] = rng.next_u64() as u8;
        }
        14 => {
            let end = (at + 1 + rng.below(32)).min(doc.len());
            doc.drain(at..end);
        }
        15 | 16 => {
            // A whole element, repeated elsewhere (duplicate names, second parents, loops).
            let end = (at + 1 + rng.below(400)).min(doc.len());
            let piece = doc[at..end].to_vec();
            let to = rng.below(doc.len() + 1);
            doc.splice(to..to, piece);
        }
        17 => {
            // Deep nesting, around the depth bound.
            let depth = [10, 62, 63, 64, 65, 200, 5_000][rng.below(7)];
            let open = "<a>".repeat(depth) + &"</a>".repeat(rng.below(2) * depth);
            doc.splice(at..at, open.bytes());
        }
        _ => doc.truncate(at),
    }
}

/// Loads `xml` and, if it loads, runs the algorithms at q = 0; `Err` only for a typed error.
fn exercise(xml: &str, base: &str, tip: &str) -> Result<(), RobotError> {
    let model = Model::from_urdf_str(xml, base, tip)?;
    let q = vec![0.0; model.nq()];
    let mut data = Data::new(&model);
    fk(&model, &mut data, &q)?;
    let frames_finite = (0..model.frame_count())
        .all(|f| data.frame(f).to_homogeneous().iter().all(|x| x.is_finite()));
    assert!(frames_finite, "FK not finite");
    assert!(
        gravity(&model, &mut data, &q)?
            .iter()
            .all(|x| x.is_finite()),
        "g not finite"
    );
    assert!(
        crba(&model, &mut data, &q)?.iter().all(|x| x.is_finite()),
        "M not finite"
    );
    assert!(
        aba(&model, &mut data, &q, &q, &q)?
            .iter()
            .all(|x| x.is_finite()),
        "ABA not finite"
    );
    Ok(())
}

/// The variant name of an error, for the tally.
fn kind(e: &RobotError) -> String {
    format!("{e:?}")
        .split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or_default()
        .to_string()
}

/// A mutated document and the chain asked of it.
struct Case {
    xml: String,
    base: &'static str,
    tip: &'static str,
}

#[test]
fn mutated_urdfs_never_panic() {
    let sawyer = String::from_utf8(common::read_fixture("robots/sawyer.urdf")).unwrap();
    let seeds: [(&str, &'static str, &'static str); 2] =
        [(SMALL, "world", "tool"), (&sawyer, "base", "right_hand")];
    for (xml, base, tip) in seeds {
        exercise(xml, base, tip).expect("the seeds are valid");
    }
    let extra: Vec<&str> = TOKENS.iter().chain(NUMBERS).chain(NAMES).copied().collect();
    let errors = RefCell::new(BTreeMap::<String, usize>::new());
    let s = fuzz::run(
        "urdf",
        3_000,
        &seeds[..],
        |rng: &mut Rng, seeds: &[(&str, &'static str, &'static str)]| {
            // Mostly the small arm; one case in 16 the 16 kB Sawyer file.
            let (xml, mut base, mut tip) = seeds[usize::from(rng.below(16) == 0)];
            let xml = if rng.chance(0.5) {
                let mut doc = xml.as_bytes().to_vec();
                for _ in 0..1 + rng.below(3) {
                    mutate(&mut doc, rng);
                }
                String::from_utf8_lossy(&doc).into_owned()
            } else {
                fuzz::mutate_text(rng, xml, &extra, 4 * xml.len())
            };
            if rng.chance(0.125) {
                base = *rng.pick(NAMES);
                tip = *rng.pick(NAMES);
            }
            Case { xml, base, tip }
        },
        |case: &Case| match exercise(&case.xml, case.base, case.tip) {
            Ok(()) => true,
            Err(e) => {
                assert!(!e.to_string().is_empty());
                *errors.borrow_mut().entry(kind(&e)).or_default() += 1;
                false
            }
        },
    );
    let errors = errors.into_inner();
    eprintln!("fuzz urdf: errors by kind: {errors:?}");
    fuzz::assert_clean(&s);
    // The mutations must reach both outcomes and many checks, or the campaign tests little.
    assert!(s.accepted > s.cases / 20, "{s}");
    assert!(
        errors.len() >= 8,
        "only {} kinds of error: {errors:?}",
        errors.len()
    );
}
