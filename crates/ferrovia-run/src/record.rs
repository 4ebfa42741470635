//! Time series of a run: written to CSV as they come (so a run that stops
//! midway keeps what it computed) and kept in memory for the summary and plots.

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use ferrovia_eom::{System, Workspace};

use crate::RunError;

/// Column layout: t, every q, every q', every element quantity, derived
/// channels the elements derive ([`System::derived_names`]); of those, the
/// recorded ones (`names`, a scenario's `record`).
#[derive(Debug, Clone)]
pub struct Channels {
    /// Recorded channels, in column order.
    pub names: Vec<String>,
    /// Column of each name (a train records tens of thousands of
    /// channels; the summary looks many of them up).
    columns: HashMap<String, usize>,
    /// Position of each recorded channel in the full row; None: all are recorded.
    keep: Option<Vec<usize>>,
    n: usize,
    /// (element index in System::elements, number of quantities).
    n_outputs: usize,
    /// Whether the accelerations `NAME''` (the solved q'') end each full row.
    accelerations: bool,
}

impl Channels {
    /// Every channel of the system.
    pub fn new(system: &System) -> Channels {
        Channels::selected(system, &[], &[])
    }

    /// The channels matching one of `patterns` (`*` = any text; none: all),
    /// plus `t` and the channels named in `always`. The accelerations
    /// `NAME''` are channels only when a pattern ends in `''`.
    pub fn selected(system: &System, patterns: &[String], always: &[String]) -> Channels {
        let accelerations = patterns.iter().any(|p| p.ends_with("''"));
        Channels::selected_with(system, patterns, always, accelerations)
    }

    /// As [`Channels::selected`], with the accelerations `NAME''` (q'' as
    /// solved at each output state) appended to the channels when
    /// `accelerations` holds, so that a scenario that records every channel
    /// can still ask for them.
    pub fn selected_with(
        system: &System,
        patterns: &[String],
        always: &[String],
        accelerations: bool,
    ) -> Channels {
        let mut names = vec!["t".to_string()];
        names.extend(system.coordinates().iter().cloned());
        names.extend(system.coordinates().iter().map(|c| format!("{c}'")));
        let mut n_outputs = 0;
        for e in system.elements() {
            for q in e.quantities() {
                names.push(format!("{}.{q}", e.name()));
                n_outputs += 1;
            }
        }
        // What the elements derive for a run (a brake block's F_t, a rigid
        // contact's slip), after every reported quantity.
        names.extend(
            system
                .derived_names()
                .map(|(element, q)| format!("{element}.{q}")),
        );
        if accelerations {
            names.extend(system.coordinates().iter().map(|c| format!("{c}''")));
        }
        let keep = (!patterns.is_empty()).then(|| {
            (0..names.len())
                .filter(|&k| {
                    k == 0
                        || always.contains(&names[k])
                        || patterns
                            .iter()
                            .any(|p| ferrovia_model::glob_match(p, &names[k]))
                })
                .collect::<Vec<usize>>()
        });
        if let Some(keep) = &keep {
            names = keep.iter().map(|&k| names[k].clone()).collect();
        }
        let columns = names
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), k))
            .collect();
        Channels {
            names,
            columns,
            keep,
            n: system.n(),
            n_outputs,
            accelerations,
        }
    }

    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.get(name).copied()
    }

    /// Fills `row` with the recorded channels from the last evaluation in
    /// `ws` at (t, q, q'); `full` is scratch for every channel.
    #[allow(clippy::too_many_arguments)]
    pub fn fill(
        &self,
        system: &System,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
        row: &mut Vec<f64>,
        full: &mut Vec<f64>,
    ) {
        match &self.keep {
            None => self.fill_all(system, ws, t, q, qd, row),
            Some(keep) => {
                self.fill_all(system, ws, t, q, qd, full);
                row.clear();
                row.extend(keep.iter().map(|&k| full[k]));
            }
        }
    }

    fn fill_all(
        &self,
        system: &System,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
        row: &mut Vec<f64>,
    ) {
        row.clear();
        row.push(t);
        row.extend_from_slice(&q[..self.n]);
        row.extend_from_slice(&qd[..self.n]);
        row.extend_from_slice(&ws.outputs[..self.n_outputs]);
        system.derived(ws, row);
        if self.accelerations {
            row.extend(ws.qdd.iter().take(self.n));
        }
    }
}

/// Writes rows to `timeseries.csv`, flushed every `flush_every` rows and at the end.
pub struct Recorder {
    pub channels: Channels,
    writer: csv::Writer<BufWriter<File>>,
    pub rows: Vec<Vec<f64>>,
    row: Vec<f64>,
    full: Vec<f64>,
    /// The number formatter's buffer, reused for every field.
    number: ryu::Buffer,
    since_flush: usize,
}

/// Writes one CSV record of numbers, each in its shortest form that parses
/// back to the same f64 (`ryu`: `0.25`, `1e-7`, `-3.0000000000000004`,
/// `NaN`, `inf`), through the reused buffer `number`: no allocation.
pub fn write_row<W: std::io::Write>(
    writer: &mut csv::Writer<W>,
    row: &[f64],
    number: &mut ryu::Buffer,
) -> csv::Result<()> {
    for &x in row {
        writer.write_field(number.format(x))?;
    }
    writer.write_record(None::<&[u8]>)
}

impl Recorder {
    pub fn create(path: &Path, channels: Channels) -> Result<Recorder, RunError> {
        let file = File::create(path).map_err(|e| RunError::io(path, e))?;
        let mut writer = csv::Writer::from_writer(BufWriter::new(file));
        writer
            .write_record(&channels.names)
            .map_err(|e| RunError::Csv(e.to_string()))?;
        writer.flush().map_err(|e| RunError::io(path, e))?;
        Ok(Recorder {
            channels,
            writer,
            rows: Vec::new(),
            row: Vec::new(),
            full: Vec::new(),
            number: ryu::Buffer::new(),
            since_flush: 0,
        })
    }

    pub fn record(
        &mut self,
        system: &System,
        ws: &Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), RunError> {
        self.channels
            .fill(system, ws, t, q, qd, &mut self.row, &mut self.full);
        write_row(&mut self.writer, &self.row, &mut self.number)
            .map_err(|e| RunError::Csv(e.to_string()))?;
        self.rows.push(self.row.clone());
        self.since_flush += 1;
        if self.since_flush >= 200 {
            self.flush()?;
        }
        Ok(())
    }

    pub fn flush(&mut self) -> Result<(), RunError> {
        self.since_flush = 0;
        self.writer
            .flush()
            .map_err(|e| RunError::Csv(e.to_string()))
    }

    /// Column `name` over all rows.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.channels.index(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::write_row;

    /// Every number reads back as the same f64 (Rust's parser, as numpy
    /// and pandas read the text), in the shortest form that does.
    #[test]
    fn numbers_round_trip_in_their_shortest_form() {
        let values = [
            0.0,
            -0.0,
            0.25,
            0.1 + 0.2,
            1e-7,
            -3.0000000000000004,
            std::f64::consts::PI * 1e-12,
            1.0 / 3.0e200,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            123456789.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // Flexible: the second record, shorter, shows that records end.
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        let mut number = ryu::Buffer::new();
        write_row(&mut w, &values, &mut number).expect("row");
        write_row(&mut w, &values[..2], &mut number).expect("second row");
        let text = String::from_utf8(w.into_inner().expect("flush")).expect("utf-8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert!(
            lines[0].starts_with("0.0,-0.0,0.25,0.30000000000000004,1e-7,-3.0000000000000004,"),
            "{}",
            lines[0]
        );
        assert!(lines[0].ends_with(",inf,-inf,NaN"), "{}", lines[0]);
        assert_eq!(lines[1], "0.0,-0.0");
        let back: Vec<f64> = lines[0]
            .split(',')
            .map(|x| x.parse().expect("number"))
            .collect();
        assert_eq!(back.len(), values.len());
        for (x, y) in values.iter().zip(&back) {
            assert!(
                x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                "{x:e} read back as {y:e}"
            );
        }
    }
}
