//! The textural prior's nearest-neighbour search over databases of real
//! windows (the bundled model's, replicated with noise) that grow tenfold:
//! the k-d tree's approximate search against looking at every window.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sillywalk::lab::knn_bench::{queries, replicated_windows};
use sillywalk::prior::kdtree::KdTree;
use sillywalk::prior::textural::SEARCH_LEAVES;
use sillywalk::prior::MotionModels;

fn bench(c: &mut Criterion) {
    let model = MotionModels::bundled().expect("bundled motion priors").textural;
    let qs = queries(&model, 64, 7);
    let mut g = c.benchmark_group("knn/64-queries");
    for size in [1_000usize, 10_000, 100_000, 1_000_000] {
        let (pts, dim) = replicated_windows(&model, size, 3);
        let tree = KdTree::build(pts, dim);
        g.bench_with_input(BenchmarkId::new("kdtree", size), &tree, |b, t| {
            b.iter(|| qs.iter().map(|q| t.knn(q, model.k, Some(SEARCH_LEAVES)).len()).sum::<usize>())
        });
        g.bench_with_input(BenchmarkId::new("brute-force", size), &tree, |b, t| {
            b.iter(|| qs.iter().map(|q| t.brute_force(q, model.k).len()).sum::<usize>())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
