//! Metrics: multi-view silhouette IoU, Hu-moment distance, counts and lengths.
