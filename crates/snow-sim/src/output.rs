//! Output: CSV time series and VTK snapshots.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::simulation::Simulation;

/// A CSV time series with a header row, written row by row.
#[derive(Debug)]
pub struct CsvSeries {
    writer: csv::Writer<File>,
    columns: usize,
}

impl CsvSeries {
    /// Creates `path` (and its folder) and writes the header.
    pub fn create(path: &Path, header: &[&str]) -> std::io::Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let mut writer = csv::Writer::from_path(path).map_err(std::io::Error::other)?;
        writer.write_record(header).map_err(std::io::Error::other)?;
        Ok(Self {
            writer,
            columns: header.len(),
        })
    }

    /// Writes one row; it must have as many values as the header.
    pub fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        if values.len() != self.columns {
            return Err(std::io::Error::other(format!(
                "row has {} values for {} columns",
                values.len(),
                self.columns
            )));
        }
        self.writer
            .write_record(values.iter().map(|v| format!("{v:e}")))
            .map_err(std::io::Error::other)
    }

    /// Flushes to disk.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }
}

/// Columns of [`energy_row`].
pub const ENERGY_COLUMNS: [&str; 10] = [
    "time_s",
    "kinetic_j",
    "rotational_j",
    "potential_j",
    "stored_j",
    "wall_work_j",
    "dissipated_j",
    "grain_contacts",
    "wall_contacts",
    "contacts_per_grain",
];

/// One row of energies and contact counts for a [`CsvSeries`] with [`ENERGY_COLUMNS`].
pub fn energy_row(sim: &Simulation) -> [f64; 10] {
    let e = sim.energies();
    let s = sim.force_stats();
    [
        sim.time(),
        e.kinetic,
        e.rotational,
        e.potential,
        e.stored,
        e.wall_work,
        e.dissipated,
        s.grain_contacts as f64,
        s.wall_contacts as f64,
        sim.contacts_per_grain(),
    ]
}

/// Writes the grains as a legacy VTK poly-data file (points with radius,
/// tag, velocity, angular velocity and force) that ParaView opens; use a
/// Glyph filter with the `radius` array to show spheres.
pub fn write_vtk(sim: &Simulation, path: &Path) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let p = sim.particles();
    let n = p.len();
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "snow-dem grains at t = {:e} s", sim.time())?;
    writeln!(w, "ASCII\nDATASET POLYDATA\nPOINTS {n} double")?;
    for x in &p.position {
        writeln!(w, "{:e} {:e} {:e}", x.x, x.y, x.z)?;
    }
    writeln!(w, "VERTICES {n} {}", 2 * n)?;
    for i in 0..n {
        writeln!(w, "1 {i}")?;
    }
    writeln!(w, "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default")?;
    for r in p.radius() {
        writeln!(w, "{r:e}")?;
    }
    writeln!(w, "SCALARS tag int 1\nLOOKUP_TABLE default")?;
    for t in p.tag() {
        writeln!(w, "{}", t.0)?;
    }
    for (name, data) in [
        ("velocity", &p.velocity),
        ("angular_velocity", &p.angular_velocity),
        ("force", &p.force),
    ] {
        writeln!(w, "VECTORS {name} double")?;
        for v in data {
            writeln!(w, "{:e} {:e} {:e}", v.x, v.y, v.z)?;
        }
    }
    w.flush()
}

/// Writes the bonds as a legacy VTK poly-data file of lines between grain
/// centres, with cell data `tensile_stress` and `shear_stress` (Pa, peak
/// rim stresses of the last pass) and `broken` (0 for intact bonds, 1 for
/// the bonds broken so far, drawn between the grains' current centres).
pub fn write_bonds_vtk(sim: &Simulation, path: &Path) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let p = sim.particles();
    let n = p.len();
    let mut lines: Vec<([usize; 2], f64, f64, u8)> = Vec::new();
    if let Some(store) = sim.bonds() {
        for (&[i, j], s) in store.ends().iter().zip(store.stresses()) {
            lines.push(([i as usize, j as usize], s.tensile, s.shear, 0));
        }
    }
    for e in sim.ruptures() {
        if let (Some(i), Some(j)) = (p.index_of(e.grains[0]), p.index_of(e.grains[1])) {
            lines.push(([i, j], e.stress.tensile, e.stress.shear, 1));
        }
    }
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "snow-dem bonds at t = {:e} s", sim.time())?;
    writeln!(w, "ASCII\nDATASET POLYDATA\nPOINTS {n} double")?;
    for x in &p.position {
        writeln!(w, "{:e} {:e} {:e}", x.x, x.y, x.z)?;
    }
    writeln!(w, "LINES {} {}", lines.len(), 3 * lines.len())?;
    for ([i, j], ..) in &lines {
        writeln!(w, "2 {i} {j}")?;
    }
    writeln!(w, "CELL_DATA {}", lines.len())?;
    writeln!(w, "SCALARS tensile_stress double 1\nLOOKUP_TABLE default")?;
    for l in &lines {
        writeln!(w, "{:e}", l.1)?;
    }
    writeln!(w, "SCALARS shear_stress double 1\nLOOKUP_TABLE default")?;
    for l in &lines {
        writeln!(w, "{:e}", l.2)?;
    }
    writeln!(w, "SCALARS broken int 1\nLOOKUP_TABLE default")?;
    for l in &lines {
        writeln!(w, "{}", l.3)?;
    }
    w.flush()
}

/// One labelled curve: (x, y) points.
pub type Curve<'a> = (&'a str, Vec<(f64, f64)>);

/// What a plot shows: title, axis labels, and whether the points are
/// joined by lines or drawn as markers joined by lines.
#[derive(Debug, Clone, Copy)]
pub struct Figure<'a> {
    /// Caption.
    pub title: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// Draw a marker at every point.
    pub markers: bool,
}

/// The stress–strain figure (stress in kPa).
const STRESS_STRAIN: Figure<'static> = Figure {
    title: "unconfined compression",
    x_label: "axial strain",
    y_label: "axial stress (kPa)",
    markers: false,
};

fn plot<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    figure: &Figure<'_>,
    curves: &[Curve<'_>],
    text: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let points = || curves.iter().flat_map(|c| c.1.iter().copied());
    let (x_min, x_max) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y_min, y_max) = points().fold((0.0f64, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let x_min = if x_min.is_finite() { x_min } else { 0.0 };
    let x_max = if x_max > x_min { x_max } else { x_min + 1.0 };
    let y_max = if y_max > y_min {
        y_min + 1.1 * (y_max - y_min)
    } else {
        y_min + 1.0
    };
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    let mut builder = ChartBuilder::on(&root);
    builder.margin(20);
    if text {
        builder
            .caption(figure.title, ("sans-serif", 22))
            .x_label_area_size(45)
            .y_label_area_size(65);
    }
    let mut chart = builder
        .build_cartesian_2d(x_min..x_max, y_min..y_max)
        .map_err(|e| e.to_string())?;
    if text {
        chart
            .configure_mesh()
            .x_desc(figure.x_label)
            .y_desc(figure.y_label)
            .draw()
            .map_err(|e| e.to_string())?;
    } else {
        // axes and a grid of tenths, without text
        let grid = BLACK.mix(0.15);
        for k in 0..=10 {
            let x = x_min + (x_max - x_min) * k as f64 / 10.0;
            let y = y_min + (y_max - y_min) * k as f64 / 10.0;
            let style = if k == 0 {
                BLACK.stroke_width(2)
            } else {
                grid.stroke_width(1)
            };
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x, y_min), (x, y_max)], style)))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x_min, y), (x_max, y)], style)))
                .map_err(|e| e.to_string())?;
        }
    }
    for (k, (label, points)) in curves.iter().enumerate() {
        let colour = colours[k % colours.len()];
        let series = chart
            .draw_series(LineSeries::new(points.iter().copied(), colour.stroke_width(2)))
            .map_err(|e| e.to_string())?;
        if text {
            series
                .label(label.to_string())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        if figure.markers {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    if text && curves.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `curves` as an SVG plot with axes, labels and a legend.
pub fn write_svg(path: &Path, figure: &Figure<'_>, curves: &[Curve<'_>]) -> Result<(), String> {
    use plotters::prelude::*;
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    plot(root, figure, curves, true)
}

/// Writes `curves` as a PNG plot: the curves over axes and a grid of
/// tenths of the ranges (the labelled version is the SVG, as the bitmap
/// backend is built without fonts).
pub fn write_png(path: &Path, figure: &Figure<'_>, curves: &[Curve<'_>]) -> Result<(), String> {
    use plotters::prelude::*;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    plot(root, figure, curves, false)
}

/// Stress–strain curves, (strain, stress in Pa), in kPa.
fn in_kpa<'a>(curves: &[Curve<'a>]) -> Vec<Curve<'a>> {
    curves
        .iter()
        .map(|(l, p)| (*l, p.iter().map(|&(x, y)| (x, y / 1e3)).collect()))
        .collect()
}

/// Writes stress–strain curves ((strain, stress in Pa) points) as an SVG
/// plot with axes, labels and a legend.
pub fn write_stress_strain_svg(path: &Path, curves: &[Curve<'_>]) -> Result<(), String> {
    write_svg(path, &STRESS_STRAIN, &in_kpa(curves))
}

/// Writes stress–strain curves as a PNG plot (see [`write_png`]).
pub fn write_stress_strain_png(path: &Path, curves: &[Curve<'_>]) -> Result<(), String> {
    write_png(path, &STRESS_STRAIN, &in_kpa(curves))
}
