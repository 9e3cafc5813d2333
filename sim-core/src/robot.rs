//! Robot shapes: a connected set of voxels on a grid (2D-VSR-Sim `Robot` built from a voxel grid).
//!
//! Cell (x, y) is column x, row y, with y = 0 the bottom row. The paper's robot is the 5-voxel biped
//! [`Shape::biped`]: two feet at (0,0) and (2,0) under a 3-voxel top row.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a set of cells is not a valid robot.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ShapeError {
    /// No cells.
    #[error("a shape needs at least one voxel")]
    Empty,
    /// The same cell twice.
    #[error("cell ({0}, {1}) appears twice")]
    Duplicate(i32, i32),
    /// Cells not connected by shared sides.
    #[error("the cells are not connected by shared sides (cell ({0}, {1}) is cut off)")]
    NotConnected(i32, i32),
    /// Too many cells or too wide a grid.
    #[error("shape too large: at most 64 voxels and coordinates within ±1000")]
    TooLarge,
}

/// A robot's voxel layout. Cells keep the order given (it is the voxel order of traces); the
/// coordinates are shifted so that the minimum x and y are 0.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shape {
    cells: Vec<(i32, i32)>,
    /// Sorted distinct x values (the controller's columns).
    column_xs: Vec<i32>,
}

impl Shape {
    /// The paper's 5-voxel biped (lab file `robotdescriptions/example.txt`): cells (0,0), (0,1),
    /// (1,1), (2,1), (2,0).
    pub fn biped() -> Shape {
        Shape::from_cells(&[(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)])
            .expect("the biped is a valid shape")
    }

    /// A shape from grid cells (x, y), y = 0 at the bottom. Must be non-empty, without duplicates,
    /// side-connected, at most 64 voxels.
    pub fn from_cells(cells: &[(i32, i32)]) -> Result<Shape, ShapeError> {
        if cells.is_empty() {
            return Err(ShapeError::Empty);
        }
        if cells.len() > 64 || cells.iter().any(|c| c.0.abs() > 1000 || c.1.abs() > 1000) {
            return Err(ShapeError::TooLarge);
        }
        for (i, c) in cells.iter().enumerate() {
            if cells[..i].contains(c) {
                return Err(ShapeError::Duplicate(c.0, c.1));
            }
        }
        let mx = cells.iter().map(|c| c.0).min().unwrap_or(0);
        let my = cells.iter().map(|c| c.1).min().unwrap_or(0);
        let cells: Vec<(i32, i32)> = cells.iter().map(|c| (c.0 - mx, c.1 - my)).collect();
        // connectivity (flood fill)
        let mut seen = vec![false; cells.len()];
        let mut stack = vec![0usize];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            let (x, y) = cells[i];
            for (j, &(a, b)) in cells.iter().enumerate() {
                if !seen[j] && (a - x).abs() + (b - y).abs() == 1 {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        if let Some(j) = seen.iter().position(|s| !s) {
            return Err(ShapeError::NotConnected(cells[j].0 + mx, cells[j].1 + my));
        }
        let mut column_xs: Vec<i32> = cells.iter().map(|c| c.0).collect();
        column_xs.sort_unstable();
        column_xs.dedup();
        Ok(Shape { cells, column_xs })
    }

    /// The cells (x, y), in voxel order.
    pub fn cells(&self) -> &[(i32, i32)] {
        &self.cells
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Always false (a shape has at least one voxel); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Number of distinct columns (the controller has one phase per column).
    pub fn columns(&self) -> usize {
        self.column_xs.len()
    }

    /// Column index (0-based, ordered by x) of voxel `i`.
    pub fn column_of(&self, i: usize) -> usize {
        let x = self.cells[i].0;
        self.column_xs.partition_point(|&c| c < x)
    }

    /// Index of the voxel at cell (x, y), if any.
    pub fn index_of(&self, x: i32, y: i32) -> Option<usize> {
        self.cells.iter().position(|&c| c == (x, y))
    }

    /// Voxels whose corners define the outcome descriptors:
    /// (bottom-left voxel, top-left voxel, top-right voxel) = (leftmost of the bottom row, leftmost
    /// and rightmost of the top row). For the biped: (0,0), (0,1), (2,1).
    pub fn descriptor_voxels(&self) -> (usize, usize, usize) {
        let ymin = self.cells.iter().map(|c| c.1).min().unwrap_or(0);
        let ymax = self.cells.iter().map(|c| c.1).max().unwrap_or(0);
        let pick = |row: i32, left: bool| {
            let mut best: Option<usize> = None;
            for (i, c) in self.cells.iter().enumerate() {
                if c.1 != row {
                    continue;
                }
                best = match best {
                    None => Some(i),
                    Some(b) => {
                        let better = if left {
                            c.0 < self.cells[b].0
                        } else {
                            c.0 > self.cells[b].0
                        };
                        Some(if better { i } else { b })
                    }
                };
            }
            best.unwrap_or(0)
        };
        (pick(ymin, true), pick(ymax, true), pick(ymax, false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn biped() {
        let b = Shape::biped();
        assert_eq!(b.len(), 5);
        assert_eq!(b.columns(), 3);
        assert_eq!(b.column_of(3), 2);
        assert_eq!(b.descriptor_voxels(), (0, 1, 3));
        assert!(Shape::from_cells(&[(0, 0), (2, 0)]).is_err());
        assert!(Shape::from_cells(&[(0, 0), (0, 0)]).is_err());
        assert!(Shape::from_cells(&[]).is_err());
    }
}
