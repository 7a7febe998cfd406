use super::*;

#[test]
fn errors_reproduce_the_paper_table_7() {
    // Husky "DR, negative slope": C_a 4.09, C_p 1.76 → 132.39 % relative to C_p.
    assert!((100.0 * relative(4.09, 1.76, 1.76) - 132.39).abs() < 0.01);
    // Rovo3 "NF, no slope": 3.23 vs 5.08 → 36.42 %.
    assert!((100.0 * relative(3.23, 5.08, 5.08) - 36.42).abs() < 0.01);
    // Eq. 10 as written divides by C_a instead: 56.97 % for the Husky segment.
    assert!((100.0 * relative(4.09, 1.76, 4.09) - 56.97).abs() < 0.01);
    assert!(relative(1.0, 1.0, 0.0).is_nan());
}
