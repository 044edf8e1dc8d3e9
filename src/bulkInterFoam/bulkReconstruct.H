/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

Function
    Foam::bulkReconstruct

Description
    The cell vector of a face field of flux per area, as fvc::reconstruct
    (finiteVolume/finiteVolume/fvc/fvcReconstruct.C) defines it:
    \f[ \vec{U}_P = \Big(\sum_f \hat{S}_f \vec{S}_f\Big)^{-1}
                    \cdot \sum_f \hat{S}_f \phi_f \f]
    with \f$\hat{S}_f = \vec{S}_f/|\vec{S}_f|\f$, summed over the cell's
    faces; the boundary values extrapolated from the cells
    (extrapolatedCalculated), as fvc::reconstruct's.

    Why it is written out: the fvc::reconstruct that Debian's packaged
    libfiniteVolume.so (openfoam 1912.200626-1+b1) provides returns, on a
    hopper's mesh (make-case's, cells with inclined faces), a z component
    about 1000 times this formula's in the hopper's bottom rows, evaluated
    on the same fields in the same process, and interFoam diverges in its
    first step; on rectangular cells both agree. Measured in foam-bulk's
    docs/numerics/2026-12-18-interfoam-hopper.md.

    Used by bulkInterFoam for the two calls interFoam makes: the momentum
    predictor's source (UEqn.H) and the velocity correction (pEqn.H), four
    times in a PISO step. The inverse of the face sum depends on the mesh
    alone: it is computed once and kept in the mesh's registry (again in each
    call on a changing mesh).

SourceFiles
    bulkReconstruct.H

\*---------------------------------------------------------------------------*/

#ifndef bulkReconstruct_H
#define bulkReconstruct_H

#include "fvCFD.H"
#include "extrapolatedCalculatedFvPatchFields.H"
#include "tensorIOField.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

//- The cells' inverse of sum_f SfHat Sf, the mesh's: kept in its registry
inline const tensorField& bulkReconstructInverse(const fvMesh& mesh)
{
    const word name("bulkReconstructInverse");
    tensorIOField* ptr = mesh.getObjectPtr<tensorIOField>(name);

    if (!ptr || mesh.changing())
    {
        const surfaceVectorField SfHat(mesh.Sf()/mesh.magSf());
        tensorField inverse
        (
            inv(fvc::surfaceSum(SfHat*mesh.Sf())().primitiveField())
        );

        if (ptr)
        {
            ptr->transfer(inverse);
        }
        else
        {
            ptr = new tensorIOField
            (
                IOobject
                (
                    name,
                    mesh.time().constant(),
                    mesh,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE
                ),
                inverse
            );
            ptr->store();
        }
    }

    return *ptr;
}


//- The cell vector of the face field tssf, in tssf's dimensions over an
//  area (a face flux [m3/s] gives a cell velocity [m/s])
inline tmp<volVectorField> bulkReconstruct
(
    const tmp<surfaceScalarField>& tssf
)
{
    const surfaceScalarField& ssf = tssf();
    const fvMesh& mesh = ssf.mesh();

    const surfaceVectorField SfHat(mesh.Sf()/mesh.magSf());

    tmp<volVectorField> tU
    (
        new volVectorField
        (
            IOobject
            (
                "bulkReconstruct(" + ssf.name() + ')',
                ssf.instance(),
                mesh,
                IOobject::NO_READ,
                IOobject::NO_WRITE
            ),
            mesh,
            dimensionedVector(ssf.dimensions()/dimArea, Zero),
            extrapolatedCalculatedFvPatchVectorField::typeName
        )
    );

    // The cells' values only: the result's boundary is extrapolated below
    tU.ref().primitiveFieldRef() =
        bulkReconstructInverse(mesh)
      & fvc::surfaceSum(SfHat*ssf)().primitiveField();

    tU.ref().correctBoundaryConditions();

    return tU;
}

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
