// Placeholder so that the metrics library has a source until issue 3 lands.
namespace hexflow { void metrics_placeholder() {} }
