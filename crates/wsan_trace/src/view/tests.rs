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
