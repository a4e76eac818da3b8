//! The view follows the world's messages and refuses what cannot happen.

use super::*;
use crate::topics::{ActorCell, CellEvent, Move};

fn forest() -> ViewState {
    // 2 x 2: fuel at (1,1) and (1,2), an obstacle at (2,2), one actor at (2,1).
    let layout = Layout {
        rows: 2,
        cols: 2,
        actors: 1,
        placed: None,
    };
    ViewState::new(
        &layout,
        10.0,
        &[true, true, false, false],
        &[false, false, false, true],
        &[Cell::new(2, 1)],
    )
}

#[test]
fn the_view_follows_the_world_and_refuses_what_it_cannot_do() {
    let mut v = forest();
    let at = |r, c| CellEvent {
        cell: Cell::new(r, c),
    };
    let grid = Changed {
        grid: true,
        ..Changed::default()
    };
    assert_eq!(v.apply(&Msg::Ignition(at(1, 1))), Ok(grid));
    assert_eq!(v.phase(0), Phase::Burning);
    assert!(matches!(
        v.apply(&Msg::Ignition(at(1, 1))),
        Err(ViewError::Impossible { .. })
    ));
    assert!(matches!(
        v.apply(&Msg::Ignition(at(2, 2))),
        Err(ViewError::Impossible { .. })
    ));
    assert!(matches!(
        v.apply(&Msg::BurnOut(at(1, 2))),
        Err(ViewError::Impossible { .. })
    ));
    assert_eq!(
        v.apply(&Msg::SensorDied(crate::topics::SensorDied {
            cell: Cell::new(1, 1),
            sensor: None,
            cause: "fire".into()
        })),
        Ok(grid)
    );
    let out = ActorCell {
        actor: 0,
        cell: Cell::new(1, 1),
    };
    assert_eq!(v.apply(&Msg::Extinguished(out)), Ok(grid));
    assert_eq!(v.phase(0), Phase::Extinguished);
    assert!(v.dead(0) && !v.dead(1));
    assert_eq!(
        v.apply(&Msg::Ignition(at(3, 1))),
        Err(ViewError::Outside(Cell::new(3, 1)))
    );
    let step = Move {
        actor: 1,
        from: Cell::new(2, 1),
        to: Cell::new(1, 1),
    };
    assert_eq!(
        v.apply(&Msg::Move(step)),
        Err(ViewError::NoActor {
            actor: 1,
            actors: 1
        })
    );
}

/// Sensors that stand anywhere: a frame gives each its level, the energy layer colours a
/// cell by the mean of the live ones standing in it (dark where all died, light grey where
/// none stands), and each sensor keeps its own colour.
#[test]
fn the_energy_of_sensors_that_stand_anywhere_is_a_cell_s_mean() {
    let layout = Layout {
        rows: 2,
        cols: 2,
        actors: 0,
        placed: Some(3),
    };
    let mut v = ViewState::new(&layout, 10.0, &[true; 4], &[false; 4], &[]);
    assert!(!v.place_sensors(&[(1.0, 1.0)]), "one position a sensor");
    // Two in the top-left cell, one on the bottom-right corner of the domain.
    assert!(v.place_sensors(&[(2.0, 3.0), (9.5, 0.5), (20.0, 20.0)]));
    assert_eq!(v.energy_colour(0), None, "no frame yet");
    use base64::Engine as _;
    let frame = |levels: &[u8]| {
        Msg::EnergyFrame(crate::topics::EnergyFrame {
            levels: base64::engine::general_purpose::STANDARD.encode(levels),
        })
    };
    assert!(matches!(
        v.apply(&frame(&[1, 2, 3, 4])),
        Err(ViewError::Levels { want: 3, .. })
    ));
    v.apply(&frame(&[255, 0, 100])).expect("a frame");
    assert_eq!(v.energy_colour(0), Some(colour::energy(128)));
    assert_eq!(v.energy_colour(1), Some(colour::NO_SENSOR));
    assert_eq!(v.energy_colour(3), Some(colour::energy(100)));
    assert_eq!(v.sensor_energy_colour(1), Some(colour::energy(0)));
    let died = |sensor, r, c| {
        Msg::SensorDied(crate::topics::SensorDied {
            cell: Cell::new(r, c),
            sensor: Some(sensor),
            cause: "battery".into(),
        })
    };
    v.apply(&died(1, 1, 1)).expect("a death");
    assert_eq!(
        v.energy_colour(0),
        Some(colour::energy(255)),
        "the live one's"
    );
    assert_eq!(v.sensor_energy_colour(1), Some(colour::ENERGY_DEAD));
    v.apply(&died(0, 1, 1)).expect("a death");
    assert_eq!(v.energy_colour(0), Some(colour::ENERGY_DEAD));
}
