//! The fluid's cell fields as VTK XML ImageData (`.vti`), the arrays appended raw.
//!
//! vtkio (which writes the particle frames) puts every array inline in base64, then
//! escapes the text for XML: on settling with half-diameter cells (80,000 cells, five
//! fields, a frame per exchange) that was 5 s of CPU in a 31 s run, on the core the
//! fluid's second thread wants. Here the XML header names each array with its offset into
//! the appended block, and the block holds each array as its byte count (UInt64, the
//! header_type) followed by its little-endian f64 values: the file is the data, written
//! as it is, with nothing to encode. ParaView, VTK's readers and vtkio read it.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// One cell array: its name, its components per cell and its values (cells x fastest).
pub struct CellArray {
    pub name: &'static str,
    pub components: usize,
    pub values: Vec<f64>,
}

/// A frame of an `n` grid of cells with its lower corner at `origin`.
pub struct ImageFrame {
    pub n: [usize; 3],
    pub origin: [f64; 3],
    pub spacing: [f64; 3],
    /// The active scalars and vectors (ParaView's defaults when it opens the file).
    pub scalars: &'static str,
    pub vectors: &'static str,
    pub arrays: Vec<CellArray>,
}

impl ImageFrame {
    /// The XML up to and including the start of the appended block (`_`).
    fn header(&self) -> String {
        let [nx, ny, nz] = self.n;
        let xyz = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
        let mut s = String::from("<?xml version=\"1.0\"?>\n");
        s += "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
        let _ = writeln!(
            s,
            "<ImageData WholeExtent=\"0 {nx} 0 {ny} 0 {nz}\" Origin=\"{}\" Spacing=\"{}\">",
            xyz(self.origin),
            xyz(self.spacing)
        );
        let _ = writeln!(s, "<Piece Extent=\"0 {nx} 0 {ny} 0 {nz}\">\n<PointData/>");
        let _ = writeln!(
            s,
            "<CellData Scalars=\"{}\" Vectors=\"{}\">",
            self.scalars, self.vectors
        );
        let mut offset = 0usize;
        for a in &self.arrays {
            let _ = writeln!(
                s,
                "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
                a.name, a.components
            );
            offset += 8 + 8 * a.values.len();
        }
        s += "</CellData>\n</Piece>\n</ImageData>\n<AppendedData encoding=\"raw\">\n_";
        s
    }

    /// Writes the frame to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let mut out = BufWriter::with_capacity(1 << 20, File::create(path)?);
        out.write_all(self.header().as_bytes())?;
        for a in &self.arrays {
            out.write_all(&((8 * a.values.len()) as u64).to_le_bytes())?;
            for v in &a.values {
                out.write_all(&v.to_le_bytes())?;
            }
        }
        out.write_all(b"\n</AppendedData>\n</VTKFile>\n")?;
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// vtkio (an independent reader) gets back every value, bit for bit, and the grid.
    #[test]
    fn vtkio_reads_the_frame_back() {
        let n = [3, 2, 4];
        let cells = 24;
        let u: Vec<f64> = (0..3 * cells).map(|k| k as f64 / 7.0 - 1.0).collect();
        let p: Vec<f64> = (0..cells).map(|k| (k as f64).sqrt() * 1e5).collect();
        let frame = ImageFrame {
            n,
            origin: [0.5, -1.0, 0.25],
            spacing: [0.1, 0.2, 0.3],
            scalars: "p",
            vectors: "U",
            arrays: vec![
                CellArray {
                    name: "U",
                    components: 3,
                    values: u.clone(),
                },
                CellArray {
                    name: "p",
                    components: 1,
                    values: p.clone(),
                },
            ],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.vti");
        frame.write(&path).unwrap();
        let vtk = vtkio::Vtk::import(&path).unwrap();
        let vtkio::model::DataSet::ImageData {
            extent,
            origin,
            spacing,
            pieces,
            ..
        } = vtk.data
        else {
            panic!("not ImageData");
        };
        assert_eq!(extent, vtkio::model::Extent::Ranges([0..=3, 0..=2, 0..=4]));
        assert_eq!(origin, [0.5, -1.0, 0.25]);
        assert_eq!(spacing, [0.1, 0.2, 0.3]);
        let piece = pieces
            .into_iter()
            .next()
            .unwrap()
            .into_loaded_piece_data(None)
            .unwrap();
        let got = |name: &str| -> Vec<f64> {
            let a = piece
                .data
                .cell
                .iter()
                .find(|a| a.name() == name)
                .unwrap_or_else(|| panic!("{name} missing"));
            let vtkio::model::Attribute::DataArray(d) = a else {
                panic!("{name} is not a data array");
            };
            d.data.clone().cast_into::<f64>().unwrap()
        };
        assert_eq!(got("U"), u);
        assert_eq!(got("p"), p);
    }
}
