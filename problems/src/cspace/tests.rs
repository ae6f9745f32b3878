use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn se3() -> CSpace {
    CSpace {
        translation: vec![[-1.0, 1.0]; 3],
        rotation: Rotation::So3,
        joints: vec![[-1.0, 1.0]],
        metric: Metric::SCALED_DEFAULT,
        robot_radius: 1.0,
    }
}

#[test]
fn interpolator_equals_interpolate_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for cs in [
        se3(),
        CSpace {
            rotation: Rotation::So2,
            translation: vec![[-1.0, 1.0]; 2],
            ..se3()
        },
    ] {
        for _ in 0..200 {
            let (a, mut b) = (cs.sample(&mut rng), cs.sample(&mut rng));
            if rng.random::<f64>() < 0.2 {
                b = a.clone(); // identical endpoints: the lerp branch
            }
            let it = cs.interpolator(&a, &b);
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for k in 0..=16 {
                let s = k as f64 / 16.0;
                cs.interpolate(&a, &b, s, &mut x);
                it.at(s, &mut y);
                assert_eq!(x, y);
            }
        }
    }
}

#[test]
fn within_answers_exactly_as_distance_does() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let planar = CSpace {
        rotation: Rotation::So2,
        translation: vec![[-1.0, 1.0]; 2],
        ..se3()
    };
    for cs in [se3(), planar] {
        for _ in 0..2000 {
            let a = cs.sample(&mut rng);
            let b = cs.sample(&mut rng);
            let d = cs.distance(&a, &b);
            // Radii around the distance itself, where rounding would show, and far off.
            for r in [d, d.next_up(), d.next_down(), 0.5 * d, 2.0 * d, 0.0, -1.0] {
                assert_eq!(cs.within(&a, &b, r), d <= r, "d={d} r={r}");
            }
            assert!(cs.weighted_translation_sq(&a, &b).sqrt() <= d);
        }
    }
}

#[test]
fn in_bounds_rejects_each_kind_of_bad_coordinate() {
    let cs = se3();
    let good = [0.5, -0.5, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0];
    assert!(cs.in_bounds(&good));
    let mut bad = Vec::new();
    for (i, v) in [(0, 1.5), (2, -1.01), (7, 1.2), (1, f64::NAN), (7, f64::NAN)] {
        let mut q = good;
        q[i] = v;
        bad.push(q.to_vec());
    }
    // A quaternion off unit, a NaN in it, wrong lengths.
    bad.push(vec![0.5, -0.5, 1.0, 0.0, 0.0, 0.1, 1.0, 0.0]);
    bad.push(vec![0.5, -0.5, 1.0, f64::NAN, 0.0, 0.0, 1.0, 0.0]);
    bad.push(good[..7].to_vec());
    bad.push([&good[..], &[0.0]].concat());
    for q in &bad {
        assert!(!cs.in_bounds(q), "{q:?}");
    }
    let planar = CSpace {
        rotation: Rotation::So2,
        translation: vec![[f64::NEG_INFINITY, f64::INFINITY]; 2],
        joints: vec![],
        ..se3()
    };
    assert!(planar.in_bounds(&[1e300, 0.0, 3.0]));
    assert!(!planar.in_bounds(&[f64::INFINITY, 0.0, 3.0]));
    assert!(!planar.in_bounds(&[0.0, 0.0, f64::INFINITY]));
    assert!(!planar.in_bounds(&[0.0, 0.0, f64::NAN]));
}

#[test]
fn samples_are_in_bounds_and_interpolation_ends_at_endpoints() {
    let cs = se3();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut out = Vec::new();
    for _ in 0..100 {
        let a = cs.sample(&mut rng);
        let b = cs.sample(&mut rng);
        assert!(cs.in_bounds(&a), "{a:?}");
        cs.interpolate(&a, &b, 0.0, &mut out);
        assert!(cs.distance(&out, &a) < 1e-9);
        cs.interpolate(&a, &b, 1.0, &mut out);
        assert!(cs.distance(&out, &b) < 1e-9);
        cs.interpolate(&a, &b, 0.5, &mut out);
        let half = cs.distance(&a, &b) / 2.0;
        assert!((cs.distance(&a, &out) - half).abs() < 1e-6);
    }
}

#[test]
fn so2_distance_wraps_around() {
    let cs = CSpace {
        translation: vec![[0.0, 1.0]; 2],
        rotation: Rotation::So2,
        joints: vec![],
        metric: Metric::EUCLIDEAN,
        robot_radius: 1.0,
    };
    let d = cs.distance(&[0.0, 0.0, 3.1], &[0.0, 0.0, -3.1]);
    assert!((d - (2.0 * PI - 6.2)).abs() < 1e-9);
}

#[test]
fn random_near_moves_the_requested_distance() {
    let cs = se3();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let q = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let n = cs.random_near(&q, 0.1, &mut rng);
    assert!(
        (cs.distance(&q, &n) - 0.1).abs() < 1e-3,
        "{}",
        cs.distance(&q, &n)
    );
}
