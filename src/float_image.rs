//! The single-channel float image every AO term, depth layer and reference is held in.

/// A single-channel float image, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<f32>,
}

impl FloatImage {
    pub fn new(width: u32, height: u32, pixels: Vec<f32>) -> Self {
        assert_eq!(pixels.len(), width as usize * height as usize);
        FloatImage { width, height, pixels }
    }

    pub fn at(&self, col: u32, row: u32) -> f32 {
        self.pixels[row as usize * self.width as usize + col as usize]
    }
}
