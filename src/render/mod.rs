//! A renderer from the basis functions (issue 5): ray-cast pixels through the
//! BVH and evaluate the radiosity of the hit leaf, no Gouraud smoothing.
