//! Colours (RGBA) of the view, as in the paper's figures where it has one.

/// Fuel, not burning.
pub const FUEL: [u8; 4] = [144, 200, 120, 255];
/// No fuel (bare ground).
pub const BARE: [u8; 4] = [235, 225, 200, 255];
/// Burning (the paper's red).
pub const BURNING: [u8; 4] = [230, 30, 30, 255];
/// Burned out by itself.
pub const BURNED: [u8; 4] = [70, 60, 55, 255];
/// Put out by an actor.
pub const EXTINGUISHED: [u8; 4] = [110, 140, 190, 255];
/// Obstacle (the paper's yellow).
pub const OBSTACLE: [u8; 4] = [255, 215, 0, 255];
/// A cell that became blocked during the run (a fallen tree): brown, unlike an
/// original obstacle.
pub const FALLEN: [u8; 4] = [139, 69, 19, 255];
/// An original obstacle cleared during the run: a pale yellow.
pub const CLEARED: [u8; 4] = [250, 240, 190, 255];
/// An actor (the paper's green oval).
pub const ACTOR: [u8; 4] = [0, 200, 0, 255];
/// A planned path (the paper's cyan line), actor 0's.
pub const PATH: [u8; 4] = [0, 255, 255, 255];
/// The paths of actors 1, 2, … in turn: the Okabe–Ito colours that a colour-blind eye
/// still tells apart, without the yellow of obstacles and the vermillion of fire.
pub const OTHER_PATHS: [[u8; 4]; 6] = [
    [204, 121, 167, 255],
    [0, 114, 178, 255],
    [230, 159, 0, 255],
    [0, 0, 0, 255],
    [86, 180, 233, 255],
    [0, 158, 115, 255],
];

/// The colour of actor `a`'s path: cyan for the first (the paper has one actor), then
/// [`OTHER_PATHS`] in turn.
pub fn path(a: usize) -> [u8; 4] {
    match a {
        0 => PATH,
        _ => OTHER_PATHS[(a - 1) % OTHER_PATHS.len()],
    }
}
/// Darkening factor (out of 256) of a cell whose sensor died.
pub const DEAD_SHADE: u16 = 140;

/// A dead sensor on the energy layer.
pub const ENERGY_DEAD: [u8; 4] = [40, 40, 40, 255];

/// A cell no sensor stands in, on the energy layer of sensors that stand anywhere.
pub const NO_SENSOR: [u8; 4] = [0xdd, 0xdd, 0xdd, 255];

/// The energy layer's colour of a remaining battery of `level`/255: a ramp through
/// the viridis colours, dark violet for empty to yellow for full, which reads in grey
/// and to a colour-blind eye alike.
pub fn energy(level: u8) -> [u8; 4] {
    const STOPS: [[u8; 3]; 5] = [
        [68, 1, 84],
        [59, 82, 139],
        [33, 145, 140],
        [94, 201, 98],
        [253, 231, 37],
    ];
    let x = u32::from(level) * 4;
    let (i, f) = ((x / 255).min(3) as usize, x - (x / 255).min(3) * 255);
    let mix = |a: u8, b: u8| ((u32::from(a) * (255 - f) + u32::from(b) * f + 127) / 255) as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [mix(a[0], b[0]), mix(a[1], b[1]), mix(a[2], b[2]), 255]
}
