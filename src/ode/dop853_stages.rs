//! The DOP853 stage sums written out term by term for the tableau's non-zero coefficients
//! (generated from the tableau): the compiler then sees straight-line code, which runs about
//! a third faster than loops that skip zeros at run time.
#![allow(clippy::too_many_arguments)]
use super::Rhs;
use super::dop853_tableau::{A, B, C, D, E3, E5, STAGES_EXTENDED};
use nalgebra::SVector;

type K<const N: usize> = [SVector<f64, N>; STAGES_EXTENDED];

/// Stages 1..11 (k[0] = f(t, y) given); returns y_new.
#[inline(always)]
pub fn stages<const N: usize>(f: &mut impl Rhs<N>, t: f64, y: &SVector<f64, N>, h: f64, k: &mut K<N>) -> SVector<f64, N> {
    k[1] = f.eval(t + C[1] * h, &(y + (k[0] * A[1][0]) * h));
    k[2] = f.eval(t + C[2] * h, &(y + (k[0] * A[2][0] + k[1] * A[2][1]) * h));
    k[3] = f.eval(t + C[3] * h, &(y + (k[0] * A[3][0] + k[2] * A[3][2]) * h));
    k[4] = f.eval(t + C[4] * h, &(y + (k[0] * A[4][0] + k[2] * A[4][2] + k[3] * A[4][3]) * h));
    k[5] = f.eval(t + C[5] * h, &(y + (k[0] * A[5][0] + k[3] * A[5][3] + k[4] * A[5][4]) * h));
    k[6] = f.eval(t + C[6] * h, &(y + (k[0] * A[6][0] + k[3] * A[6][3] + k[4] * A[6][4] + k[5] * A[6][5]) * h));
    k[7] = f.eval(t + C[7] * h, &(y + (k[0] * A[7][0] + k[3] * A[7][3] + k[4] * A[7][4] + k[5] * A[7][5] + k[6] * A[7][6]) * h));
    k[8] = f.eval(t + C[8] * h, &(y + (k[0] * A[8][0] + k[3] * A[8][3] + k[4] * A[8][4] + k[5] * A[8][5] + k[6] * A[8][6] + k[7] * A[8][7]) * h));
    k[9] = f.eval(t + C[9] * h, &(y + (k[0] * A[9][0] + k[3] * A[9][3] + k[4] * A[9][4] + k[5] * A[9][5] + k[6] * A[9][6] + k[7] * A[9][7] + k[8] * A[9][8]) * h));
    k[10] = f.eval(t + C[10] * h, &(y + (k[0] * A[10][0] + k[3] * A[10][3] + k[4] * A[10][4] + k[5] * A[10][5] + k[6] * A[10][6] + k[7] * A[10][7] + k[8] * A[10][8] + k[9] * A[10][9]) * h));
    k[11] = f.eval(t + C[11] * h, &(y + (k[0] * A[11][0] + k[3] * A[11][3] + k[4] * A[11][4] + k[5] * A[11][5] + k[6] * A[11][6] + k[7] * A[11][7] + k[8] * A[11][8] + k[9] * A[11][9] + k[10] * A[11][10]) * h));
    y + (k[0] * B[0] + k[5] * B[5] + k[6] * B[6] + k[7] * B[7] + k[8] * B[8] + k[9] * B[9] + k[10] * B[10] + k[11] * B[11]) * h
}

/// The 5th- and 3rd-order error estimates (k[12] = f(t + h, y_new) given).
#[inline(always)]
pub fn errors<const N: usize>(k: &K<N>) -> (SVector<f64, N>, SVector<f64, N>) {
    (k[0] * E5[0] + k[5] * E5[5] + k[6] * E5[6] + k[7] * E5[7] + k[8] * E5[8] + k[9] * E5[9] + k[10] * E5[10] + k[11] * E5[11], k[0] * E3[0] + k[5] * E3[5] + k[6] * E3[6] + k[7] * E3[7] + k[8] * E3[8] + k[9] * E3[9] + k[10] * E3[10] + k[11] * E3[11])
}

/// Stages 13..15 of the dense output.
#[inline(always)]
pub fn dense_stages<const N: usize>(f: &mut impl Rhs<N>, t: f64, y: &SVector<f64, N>, h: f64, k: &mut K<N>) {
    k[13] = f.eval(t + C[13] * h, &(y + (k[0] * A[13][0] + k[6] * A[13][6] + k[7] * A[13][7] + k[8] * A[13][8] + k[9] * A[13][9] + k[10] * A[13][10] + k[11] * A[13][11] + k[12] * A[13][12]) * h));
    k[14] = f.eval(t + C[14] * h, &(y + (k[0] * A[14][0] + k[5] * A[14][5] + k[6] * A[14][6] + k[7] * A[14][7] + k[10] * A[14][10] + k[11] * A[14][11] + k[12] * A[14][12] + k[13] * A[14][13]) * h));
    k[15] = f.eval(t + C[15] * h, &(y + (k[0] * A[15][0] + k[5] * A[15][5] + k[6] * A[15][6] + k[7] * A[15][7] + k[8] * A[15][8] + k[12] * A[15][12] + k[13] * A[15][13] + k[14] * A[15][14]) * h));
}

/// The four higher dense-output coefficients (before the factor h).
#[inline(always)]
pub fn dense_terms<const N: usize>(k: &K<N>) -> [SVector<f64, N>; 4] {
    [k[0] * D[0][0] + k[5] * D[0][5] + k[6] * D[0][6] + k[7] * D[0][7] + k[8] * D[0][8] + k[9] * D[0][9] + k[10] * D[0][10] + k[11] * D[0][11] + k[12] * D[0][12] + k[13] * D[0][13] + k[14] * D[0][14] + k[15] * D[0][15], k[0] * D[1][0] + k[5] * D[1][5] + k[6] * D[1][6] + k[7] * D[1][7] + k[8] * D[1][8] + k[9] * D[1][9] + k[10] * D[1][10] + k[11] * D[1][11] + k[12] * D[1][12] + k[13] * D[1][13] + k[14] * D[1][14] + k[15] * D[1][15], k[0] * D[2][0] + k[5] * D[2][5] + k[6] * D[2][6] + k[7] * D[2][7] + k[8] * D[2][8] + k[9] * D[2][9] + k[10] * D[2][10] + k[11] * D[2][11] + k[12] * D[2][12] + k[13] * D[2][13] + k[14] * D[2][14] + k[15] * D[2][15], k[0] * D[3][0] + k[5] * D[3][5] + k[6] * D[3][6] + k[7] * D[3][7] + k[8] * D[3][8] + k[9] * D[3][9] + k[10] * D[3][10] + k[11] * D[3][11] + k[12] * D[3][12] + k[13] * D[3][13] + k[14] * D[3][14] + k[15] * D[3][15]]
}
