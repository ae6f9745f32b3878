//! `rigid-maze.cells` and `rigid-maze-rod.cells`, read by the problems' test binaries.
#![allow(dead_code)]

use std::path::Path;

/// The maze's tunnel cells as `generate.py` wrote them.
pub struct MazeCells {
    /// Cell size.
    pub size: f64,
    /// Corner of cell (0, 0, 0).
    pub origin: [f64; 3],
    /// The main tunnel, top to bottom.
    pub main: Vec<[i32; 3]>,
    /// The rooms where a rod can turn (none in rigid-maze, whose robot turns anywhere).
    pub rooms: Vec<[i32; 3]>,
    /// Each dead end, from the main tunnel out.
    pub dead: Vec<Vec<[i32; 3]>>,
}

impl MazeCells {
    /// The centre of cell `c`.
    pub fn centre(&self, c: [i32; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + self.size * (c[a] as f64 + 0.5))
    }
}

/// Cells `i,j,k` separated by spaces (a line of `rigid-maze.cells`).
fn cell_list(line: &str) -> Vec<[i32; 3]> {
    line.split_whitespace()
        .map(|c| {
            let v: Vec<i32> = c.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// Reads `problems/rigid-maze.cells`.
pub fn maze_cells() -> MazeCells {
    maze_cells_of("rigid-maze")
}

/// Reads `problems/NAME.cells`.
pub fn maze_cells_of(name: &str) -> MazeCells {
    let cells = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("{name}.cells")),
    )
    .unwrap();
    let list = |key: &str| cell_list(cells.lines().find_map(|l| l.strip_prefix(key)).unwrap());
    let grid: Vec<f64> = cells
        .lines()
        .find_map(|l| l.strip_prefix("grid "))
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    MazeCells {
        size: grid[0],
        origin: [grid[1], grid[2], grid[3]],
        main: list("main "),
        rooms: list("rooms "),
        dead: cells
            .lines()
            .filter_map(|l| l.strip_prefix("dead "))
            .map(cell_list)
            .collect(),
    }
}
