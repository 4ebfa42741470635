//! A `wheel_rail` geometry of `kind: profiles`: the wheel and rail profile
//! files read (relative to the model file), placed, and their rigid contact
//! table built once; every problem a located diagnostic.

use std::sync::{Arc, Mutex, Weak};

use ferrovia_contact::{ContactTable, Grid, Kind, Placement, Profile, SearchOptions, Wheelset};

use super::*;

/// The numbers of a `profiles` geometry, evaluated.
pub(super) struct ProfilesInput<'a> {
    pub wheel: &'a str,
    pub rail: &'a str,
    pub placement: Placement,
    pub y_max: f64,
    pub y_step: f64,
}

/// What identifies a table: both profiles' points, the placement and the grid.
type Key = (Vec<u64>, Vec<u64>, [u64; 9]);

/// Tables built by this process, shared by every element (and model) with
/// the same profiles, placement and grid while one of them holds it: the
/// four wheels of a bogie build one table, not four.
static TABLES: Mutex<Vec<(Key, Weak<ContactTable>)>> = Mutex::new(Vec::new());

/// The table, or None after the diagnostics that say why not. `path` is the
/// element's document path.
pub(super) fn contact_table(
    cx: &mut Cx,
    g: &ProfilesInput,
    path: &str,
) -> Option<Arc<ContactTable>> {
    let base = std::path::Path::new(&cx.source_name)
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let mut read = |file: &str, field: &str, kind: Kind| {
        let full = base.join(file);
        let fpath = format!("{path}.geometry.{field}");
        if !full.is_file() {
            cx.push(
                Diagnostic::error(
                    &fpath,
                    format!("{field} profile `{}` not found", full.display()),
                )
                .expected("a SIMPACK profile (.prw, .prr) or a two-column file (y z)")
                .hint("the path is relative to the model file"),
            );
            return None;
        }
        match Profile::load(&full, kind) {
            Ok(p) => Some(p),
            Err(e) => {
                let at = match e.line {
                    0 => e.file.clone(),
                    n => format!("{}:{n}", e.file),
                };
                let mut d = Diagnostic::error(&fpath, format!("{at}: {}", e.message))
                    .expected(format!("a valid {field} profile"));
                if let Some(h) = &e.hint {
                    d = d.hint(h.clone());
                }
                cx.push(d);
                None
            }
        }
    };
    let wheel = read(g.wheel, "wheel", Kind::Wheel);
    let rail = read(g.rail, "rail", Kind::Rail);
    let (wheel, rail) = (wheel?, rail?);
    let bits = |p: &Profile| {
        p.points
            .iter()
            .flat_map(|q| [q.0.to_bits(), q.1.to_bits()])
            .collect()
    };
    let pl = g.placement;
    let key: Key = (
        bits(&wheel),
        bits(&rail),
        [
            pl.gauge,
            pl.gauge_height,
            pl.inclination,
            pl.cant,
            pl.fb_dist,
            pl.fb_pos,
            pl.r_nom,
            g.y_max,
            g.y_step,
        ]
        .map(f64::to_bits),
    );
    let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    tables.retain(|(_, t)| t.strong_count() > 0);
    if let Some(t) = tables
        .iter()
        .find(|(k, _)| *k == key)
        .and_then(|(_, t)| t.upgrade())
    {
        return Some(t);
    }
    let gpath = format!("{path}.geometry");
    let fail = |e: ferrovia_contact::ContactError| {
        // The contact crate's hints name CLI options: ours name the keys.
        let msg = e.to_string();
        let msg = msg.split("; hint:").next().unwrap_or_default().to_string();
        Diagnostic::error(&gpath, msg)
            .expected("a wheel profile that touches the rail profile at every y of the table")
            .hint("check gauge, fb_dist, fb_pos and the element's r0 against the profiles, or a smaller y_max")
    };
    let ws = match Wheelset::new(wheel, rail, pl, SearchOptions::default()) {
        Ok(ws) => ws,
        Err(e) => {
            cx.push(fail(e));
            return None;
        }
    };
    let grid = Grid {
        from: -g.y_max,
        step: g.y_step,
        to: g.y_max,
    };
    match ContactTable::build(&ws, grid, 0.0, None) {
        Ok(t) => {
            let t = Arc::new(t);
            tables.push((key, Arc::downgrade(&t)));
            Some(t)
        }
        Err(e) => {
            cx.push(fail(e));
            None
        }
    }
}
