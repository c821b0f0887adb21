//! OBJ/MTL import (tobj): quads as they are, triangles as degenerate quads.
