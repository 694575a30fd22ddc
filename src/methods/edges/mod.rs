//! Method `edges`: wire art from mesh edges (Yeh, Le, Hou, Lee 2022).
